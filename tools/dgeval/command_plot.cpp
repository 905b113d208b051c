// dgeval plot horizon|domains|gap|overlay|diagnostics: PNG figures (cairo) with the plotted numbers
// as CSV beside them (docs/dgeval.md, "plot").
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/metrics/figures.hpp"

namespace dgkit::tools::dgeval {

namespace {

void done(const std::string& png, const metrics::Figure& f) {
  std::filesystem::path csv = png;
  csv.replace_extension(".csv");
  std::cout << "wrote " << png << " (" << f.png.size() << " bytes) and " << csv.string() << "\n";
}

void write_and_report(const std::string& png, const metrics::Figure& f) {
  metrics::write_figure(png, f);
  done(png, f);
}

std::vector<metrics::RunSpec> specs_of(const std::vector<std::string>& runs) {
  std::vector<metrics::RunSpec> specs;
  for (const auto& r : runs) specs.push_back(metrics::parse_run_spec(r));
  return specs;
}

void check_png_name(const std::string& out) {
  if (std::filesystem::path(out).extension() != ".png")
    throw UsageError("-o: expected a file name ending in .png (the CSV goes beside it), got '" + out + "'");
}

// "METHOD=PREDICTIONS.csv" of --pred, read.
std::pair<std::string, metrics::Predictions> read_method_predictions(const std::string& p) {
  const auto eq = p.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
    throw UsageError("--pred '" + p + "': expected METHOD=PREDICTIONS.csv");
  return {p.substr(0, eq), metrics::read_predictions(p.substr(eq + 1))};
}

struct RunsArgs {
  std::vector<std::string> runs;
  std::string output;
  MetricArgs metric;
};

void add_runs_options(CLI::App* c, RunsArgs* a) {
  c->add_option("runs", a->runs, "runs as METHOD,DATASET,PREDICTIONS.csv")->required();
  c->add_option("-o,--output", a->output, "PNG to write (FILE.csv beside it)")->required();
}

void add_horizon(CLI::App* plot) {
  auto a = std::make_shared<RunsArgs>();
  auto by_domain = std::make_shared<bool>(false);
  CLI::App* c = plot->add_subcommand("horizon", "error against horizon, a line per method");
  add_runs_options(c, a.get());
  c->add_flag("--by-domain", *by_domain, "a line per method and domain (environment)");
  add_eval_options(c, &a->metric);
  c->callback([a, by_domain] {
    const metrics::EvalOptions eo = eval_options(a->metric);
    check_png_name(a->output);
    write_and_report(a->output, metrics::horizon_figure(metrics::score_runs(specs_of(a->runs), eo), *by_domain));
  });
}

void add_domains(CLI::App* plot) {
  auto a = std::make_shared<RunsArgs>();
  a->metric.eval.bootstrap = 1000;
  auto train = std::make_shared<std::vector<std::string>>();
  auto metric = std::make_shared<metrics::TableMetric>(metrics::TableMetric::kAde);
  CLI::App* c = plot->add_subcommand("domains", "a metric per domain, bars per method, 95 % intervals");
  add_runs_options(c, a.get());
  add_enum(c, "--metric", *metric, metrics::kTableMetrics,
           "ade, fde, long_err, lat_err, minade, minfde, miss_rate or brier_minfde");
  c->add_option("--train-env", *train, "training domain(s), marked (repeatable)");
  auto vs = std::make_shared<std::string>();
  c->add_option("--vs", *vs, "draw every other method's paired difference to this method instead");
  name_flag("vs", "--vs");
  add_table_by_options(c, &a->metric);
  add_eval_options(c, &a->metric);
  c->callback([a, train, metric, vs] {
    const metrics::EvalOptions eo = eval_options(a->metric);
    check_png_name(a->output);
    const auto t = score_table(specs_of(a->runs), eo, *metric, {train->begin(), train->end()}, *vs);
    write_and_report(a->output, vs->empty() ? metrics::domain_figure(t) : metrics::difference_figure(t));
  });
}

void add_gap(CLI::App* plot) {
  auto a = std::make_shared<RunsArgs>();
  a->metric.eval.bootstrap = 1000;
  auto metric = std::make_shared<metrics::TableMetric>(metrics::TableMetric::kAde);
  auto reference = std::make_shared<std::string>();
  auto vs = std::make_shared<std::string>();
  CLI::App* c = plot->add_subcommand(
      "gap",
      "each test domain's metric over the in-domain one per method, 95 % intervals (paired where the drives are)");
  add_runs_options(c, a.get());
  c->add_option("--reference", *reference, "the in-domain environment the ratios divide by")->required();
  name_flag("reference", "--reference");
  add_enum(c, "--metric", *metric, metrics::kTableMetrics,
           "ade, fde, long_err, lat_err, minade, minfde, miss_rate or brier_minfde");
  c->add_option("--vs", *vs, "also every other method's ratio minus this method's, paired intervals (a second chart)");
  name_flag("vs", "--vs");
  add_eval_options(c, &a->metric);
  c->callback([a, metric, reference, vs] {
    const metrics::EvalOptions eo = eval_options(a->metric);
    check_png_name(a->output);
    const metrics::ScoredRuns scored = metrics::score_runs(specs_of(a->runs), eo);
    write_and_report(a->output, metrics::gap_figure(metrics::gap_table(scored, *metric, *reference, *vs)));
  });
}

struct OverlayArgs {
  std::string dataset, sequence, output;
  std::int64_t index = 0;
  std::vector<std::string> preds;
  std::string routemaps = "default";
  FutureOptions future;
};

void add_overlay(CLI::App* plot) {
  auto a = std::make_shared<OverlayArgs>();
  CLI::App* c = plot->add_subcommand(
      "overlay", "one frame: camera image | route-map crop | top-down axes, ground truth and predictions");
  c->add_option("--dataset", a->dataset, "dgkit dataset folder")->required();
  c->add_option("--sequence", a->sequence, "sequence name")->required();
  name_flag("sequence", "--sequence");
  c->add_option("--index", a->index, "frame index")->required();
  name_flag("index", "--index");
  c->add_option("--pred", a->preds, "METHOD=PREDICTIONS.csv (repeatable)");
  c->add_option("--routemaps", a->routemaps, "route-map set (DATASET/routemaps/NAME); none drawn when absent")
      ->capture_default_str();
  c->add_option("-o,--output", a->output, "PNG to write (FILE.csv beside it)")->required();
  c->add_option("--points", a->future.points, "query times of the ground truth")->capture_default_str();
  c->add_option("--horizon", a->future.horizon_s, "last query time (s)")->capture_default_str();
  c->add_option("--max-gap", a->future.max_gap_s, "no ground truth inside a longer gap (s)")->capture_default_str();
  c->callback([a] {
    throw_if_invalid(a->future.check());
    check_png_name(a->output);
    std::vector<std::pair<std::string, metrics::Predictions>> loaded;
    for (const auto& p : a->preds) loaded.push_back(read_method_predictions(p));
    const Dataset ds = read_dataset(a->dataset, metrics::metrics_read_options());
    metrics::OverlayRequest r{&ds, a->sequence, a->index, {}, a->routemaps, a->future};
    for (const auto& [m, p] : loaded) r.methods.emplace_back(m, &p);
    write_and_report(a->output, metrics::overlay_figure(r));
  });
}

struct DiagnosticsArgs {
  std::vector<std::string> datasets;
  metrics::DiagnosticsFigure what = metrics::DiagnosticsFigure::kSpeed;
  std::string output;
  metrics::DiagnoseOptions opts;
  double turn_deg = 15.0;
};

void add_diagnostics(CLI::App* plot) {
  auto a = std::make_shared<DiagnosticsArgs>();
  CLI::App* c = plot->add_subcommand("diagnostics", "a diagnostic distribution per domain (see diagnose)");
  c->add_option("--dataset", a->datasets, "dgkit dataset folder (repeatable)")->required();
  add_enum(c, "--what", a->what, metrics::kDiagnosticsFigures, "speed, curvature or turns");
  c->add_option("-o,--output", a->output, "PNG to write (FILE.csv beside it)")->required();
  add_diagnose_options(c, &a->opts, &a->turn_deg);
  c->callback([a] {
    a->opts.turn_threshold_rad = turn_threshold_rad(a->turn_deg);
    throw_if_invalid(a->opts.check());
    check_png_name(a->output);
    const std::vector<Dataset> dss = read_datasets(a->datasets);
    std::vector<const Dataset*> ptrs;
    for (const auto& d : dss) ptrs.push_back(&d);
    write_and_report(a->output, metrics::diagnostics_figure(metrics::diagnose(ptrs, a->opts), a->what));
  });
}

}  // namespace

void add_plot(CLI::App& app) {
  CLI::App* plot = app.add_subcommand("plot", "figures as PNG, the plotted numbers as CSV beside them");
  plot->require_subcommand(1);
  add_horizon(plot);
  add_domains(plot);
  add_gap(plot);
  add_overlay(plot);
  add_diagnostics(plot);
}

}  // namespace dgkit::tools::dgeval
