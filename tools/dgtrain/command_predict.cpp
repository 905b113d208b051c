// dgtrain predict --model CKPT|RUN_DIR --dataset DIR -o PRED.csv
#include <iostream>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/metrics/predictions.hpp"
#include "dgkit/train/train.hpp"
#include "seeds.hpp"

namespace dgkit::tools::dgtrain {

metrics::Predictions predictions_of(const std::vector<train::PredictedTrajectory>& trajs, const std::string& file) {
  metrics::Predictions preds;
  preds.file = file;
  for (const auto& t : trajs) {
    metrics::PredictionSample s;
    s.sequence = t.sequence;
    s.index = t.index;
    for (std::size_t k = 0; k < t.t.size(); ++k) s.points.push_back({t.t[k], t.x[k], t.y[k], 0});
    preds.samples.push_back(std::move(s));
  }
  return preds;
}

namespace {

void write_one(const train::PredictOptions& p, const std::string& out) {
  const auto trajs = train::predict(p, [](const std::string& s) { std::cerr << "dgtrain: warning: " << s << "\n"; });
  const metrics::Predictions preds = predictions_of(trajs, out);
  std::size_t rows = 0;
  for (const auto& t : trajs) rows += t.t.size();
  metrics::write_predictions(out, preds);
  std::cout << "wrote " << preds.samples.size() << " predicted frames (" << rows << " rows) to " << out << "\n";
}

}  // namespace

void add_predict(CLI::App& app) {
  CLI::App* c = app.add_subcommand("predict", "write a trained model's predictions (docs/predictions.md) for dgeval");
  auto p = std::make_shared<train::PredictOptions>();
  auto out = std::make_shared<std::string>();
  c->add_option("--model", p->model,
                "model.pt of a finished run, its run folder, or a dgtrain --seeds run folder (each seed-<N> run is "
                "predicted into PRED.seed-<N>.csv)")
      ->required();
  c->add_option("--dataset", p->dataset, "dgkit dataset folder")->required();
  c->add_option("-o,--output", *out, "predictions CSV to write")->required();
  c->add_option("--map", p->map,
                "models trained with --routemaps live: the map of this dataset (OSM or OpenDRIVE; "
                "default: the model's own, when it was trained with one)");
  c->add_option("--map-cache", p->map_cache,
                "models trained with --routemaps live: parsed road graph cache: none, auto or a file "
                "(default: the model's own)");
  c->add_option("--poses", p->poses,
                "pose set of the dataset to predict from (default: frames.csv); "
                "score with dgeval against the same poses");
  c->add_option("--batch", p->batch, "frames per forward pass")->capture_default_str();
  c->add_option("--threads", p->threads, "torch threads (0 = all cores)")->capture_default_str();
  add_enum(c, "--device", p->device, train::kDeviceNames, "where torch runs: " + train::kDeviceNames.choices());
  c->callback([p, out] {
    for (const auto& m : models_of(p->model)) {
      train::PredictOptions one = *p;
      one.model = m.model;
      write_one(one, m.seed ? seed_predictions_path(*out, *m.seed).string() : *out);
    }
  });
}

}  // namespace dgkit::tools::dgtrain
