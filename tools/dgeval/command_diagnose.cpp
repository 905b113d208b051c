// dgeval diagnose: domain-shift diagnostics per environment (docs/dgeval.md, "diagnose").
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/metrics/diagnose.hpp"

namespace dgkit::tools::dgeval {

namespace {

struct DiagnoseArgs {
  std::vector<std::string> datasets;
  metrics::DiagnosticsFormat format = metrics::DiagnosticsFormat::kText;
  std::string output;
  double turn_deg = 15.0;
  metrics::DiagnoseOptions opts;
};

}  // namespace

void add_diagnose_options(CLI::App* c, metrics::DiagnoseOptions* o, double* turn_deg) {
  add_diagnose_sampling_options(c, o);
  c->add_option("--turn-deg", *turn_deg, "turn class threshold, as --by turn (deg)")->capture_default_str();
  name_flag("turn_deg", "--turn-deg");
  c->add_option("--points", o->future.points, "query times per frame")->capture_default_str();
  c->add_option("--horizon", o->future.horizon_s, "last query time (s)")->capture_default_str();
  c->add_option("--max-gap", o->future.max_gap_s, "no ground truth inside a longer gap between frames (s)")
      ->capture_default_str();
}

void add_diagnose_sampling_options(CLI::App* c, metrics::DiagnoseOptions* o) {
  c->add_option("--image-every", o->image_every, "read the image and crop of every N-th frame of a sequence")
      ->capture_default_str();
  name_flag("image_every", "--image-every");
  c->add_option("--routemaps", o->routemaps, "route-map set for the occupancy (DATASET/routemaps/NAME)")
      ->capture_default_str();
  name_flag("routemaps", "--routemaps");
  c->add_option("--speed-bin", o->speed_bin, "speed histogram bin width (m/s)")->capture_default_str();
  name_flag("speed_bin", "--speed-bin");
  c->add_option("--curvature-bin", o->curvature_bin, "curvature histogram bin width (1/m)")->capture_default_str();
  name_flag("curvature_bin", "--curvature-bin");
  c->add_option("--min-path", o->min_path_m, "futures shorter than this have no curvature (m)")->capture_default_str();
  name_flag("min_path_m", "--min-path");
}

std::vector<Dataset> read_datasets(const std::vector<std::string>& folders) {
  std::vector<Dataset> dss;
  for (const auto& d : folders) dss.push_back(read_dataset(d, metrics::metrics_read_options()));
  return dss;
}

void add_diagnose(CLI::App& app) {
  auto a = std::make_shared<DiagnoseArgs>();
  CLI::App* c = app.add_subcommand(
      "diagnose", "per-domain speed, curvature, turn classes, image brightness/contrast, route-map occupancy");
  c->add_option("--dataset", a->datasets, "dgkit dataset folder (repeatable)")->required();
  add_enum(c, "--format", a->format, metrics::kDiagnosticsFormats, "text, json or csv");
  c->add_option("-o,--output", a->output, "write here instead of stdout");
  add_diagnose_options(c, &a->opts, &a->turn_deg);
  c->callback([a] {
    a->opts.turn_threshold_rad = turn_threshold_rad(a->turn_deg);
    throw_if_invalid(a->opts.check());
    const std::vector<Dataset> dss = read_datasets(a->datasets);
    std::vector<const Dataset*> ptrs;
    for (const auto& d : dss) ptrs.push_back(&d);
    emit(a->output, metrics::render_diagnostics(metrics::diagnose(ptrs, a->opts), a->format));
  });
}

}  // namespace dgkit::tools::dgeval
