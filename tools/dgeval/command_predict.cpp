// dgeval predict: the predictions of a built-in baseline as a predictions file (docs/dgeval.md).
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"

namespace dgkit::tools::dgeval {

namespace {

struct PredictArgs {
  metrics::Baseline baseline = metrics::Baseline::kCv;
  double accel_window_s = kAccelWindowS;
  std::string dataset;
  std::string output;
  FutureOptions future;
};

}  // namespace

void add_predict(CLI::App& app) {
  auto a = std::make_shared<PredictArgs>();
  CLI::App* c = app.add_subcommand("predict", "write the predictions of a built-in baseline");
  add_enum(c, "--baseline", a->baseline, metrics::kBaselines, metrics::kBaselineNames)->required()->default_str("");
  c->add_option("--accel-window", a->accel_window_s, "ca: the past window of the acceleration (s)")
      ->capture_default_str();
  name_flag("accel_window_s", "--accel-window");
  c->add_option("--dataset", a->dataset, "dgkit dataset folder")->required();
  c->add_option("-o,--output", a->output, "predictions CSV to write")->required();
  c->add_option("--points", a->future.points, "query times per frame")->capture_default_str();
  c->add_option("--horizon", a->future.horizon_s, "last query time (s)")->capture_default_str();
  c->callback([a] {
    throw_if_invalid(a->future.check());
    check_accel_window(a->accel_window_s);
    const Dataset ds = read_dataset(a->dataset, metrics::metrics_read_options());
    const auto preds = metrics::predict_baseline(ds, a->baseline, a->future, a->accel_window_s);
    metrics::write_predictions(a->output, preds);
    std::size_t rows = 0;
    for (const auto& s : preds.samples) rows += s.points.size();
    std::cout << "wrote " << preds.samples.size() << " predicted frames (" << rows << " rows) to " << a->output << "\n";
  });
}

}  // namespace dgkit::tools::dgeval
