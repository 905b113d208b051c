// dgeval plot horizon|domains|overlay|diagnostics: PNG figures (cairo) with the plotted numbers
// as CSV beside them (docs/dgeval.md, "plot").
#include <iostream>
#include <memory>

#include "../common/cli.hpp"
#include "common.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/metrics/figures.hpp"

namespace dgkit::tools::dgeval {

namespace {

ReadOptions light() {
  ReadOptions ro;
  ro.verify_checksums = false;
  ro.check_images = false;
  return ro;
}

void done(const std::string& png, const metrics::Figure& f) {
  std::filesystem::path csv = png;
  csv.replace_extension(".csv");
  std::cout << "wrote " << png << " (" << f.png.size() << " bytes) and " << csv.string() << "\n";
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

}  // namespace

void add_plot(CLI::App& app) {
  CLI::App* plot = app.add_subcommand("plot", "figures as PNG, the plotted numbers as CSV beside them");
  plot->require_subcommand(1);

  {  // horizon
    auto a = std::make_shared<Args>();
    auto runs = std::make_shared<std::vector<std::string>>();
    auto by_domain = std::make_shared<bool>(false);
    CLI::App* c = plot->add_subcommand("horizon", "error against horizon, a line per method");
    c->add_option("runs", *runs, "runs as METHOD,DATASET,PREDICTIONS.csv")->required();
    c->add_option("-o,--output", a->output, "PNG to write (FILE.csv beside it)")->required();
    c->add_flag("--by-domain", *by_domain, "a line per method and domain (environment)");
    add_eval_options(c, a.get());
    c->callback([a, runs, by_domain] {
      check_common(*a);
      check_png_name(a->output);
      const auto scored = metrics::score_runs(specs_of(*runs), to_eval_options(*a));
      const auto fig = metrics::horizon_figure(scored, *by_domain);
      metrics::write_figure(a->output, fig);
      done(a->output, fig);
    });
  }
  {  // domains
    auto a = std::make_shared<Args>();
    a->eval.bootstrap = 1000;
    auto runs = std::make_shared<std::vector<std::string>>();
    auto train = std::make_shared<std::vector<std::string>>();
    auto metric = std::make_shared<std::string>("ade");
    CLI::App* c = plot->add_subcommand("domains", "a metric per domain, bars per method, 95 % intervals");
    c->add_option("runs", *runs, "runs as METHOD,DATASET,PREDICTIONS.csv")->required();
    c->add_option("-o,--output", a->output, "PNG to write (FILE.csv beside it)")->required();
    c->add_option("--metric", *metric, "ade, fde, long_err, lat_err, minade, minfde, miss_rate or brier_minfde")
        ->capture_default_str();
    c->add_option("--train-env", *train, "training domain(s), marked (repeatable)");
    add_eval_options(c, a.get());
    c->callback([a, runs, train, metric] {
      check_common(*a);
      check_png_name(a->output);
      const auto t = metrics::compare_runs(specs_of(*runs), to_eval_options(*a), *metric, {train->begin(), train->end()});
      const auto fig = metrics::domain_figure(t);
      metrics::write_figure(a->output, fig);
      done(a->output, fig);
    });
  }
  {  // overlay
    auto a = std::make_shared<Args>();
    auto preds = std::make_shared<std::vector<std::string>>();
    auto seq = std::make_shared<std::string>();
    auto index = std::make_shared<std::int64_t>(0);
    auto routemaps = std::make_shared<std::string>("default");
    CLI::App* c = plot->add_subcommand(
        "overlay", "one frame: camera image | route-map crop | top-down axes, ground truth and predictions");
    c->add_option("--dataset", a->dataset, "dgkit dataset folder")->required();
    c->add_option("--sequence", *seq, "sequence name")->required();
    c->add_option("--index", *index, "frame index")->required();
    c->add_option("--pred", *preds, "METHOD=PREDICTIONS.csv (repeatable)");
    c->add_option("--routemaps", *routemaps, "route-map set (DATASET/routemaps/NAME); none drawn when absent")
        ->capture_default_str();
    c->add_option("-o,--output", a->output, "PNG to write (FILE.csv beside it)")->required();
    c->add_option("--points", a->eval.future.points, "query times of the ground truth")->capture_default_str();
    c->add_option("--horizon", a->eval.future.horizon_s, "last query time (s)")->capture_default_str();
    c->add_option("--max-gap", a->eval.future.max_gap_s, "no ground truth inside a longer gap (s)")
        ->capture_default_str();
    c->callback([a, preds, seq, index, routemaps] {
      if (std::string e = a->eval.future.check(); !e.empty()) throw UsageError(e);
      check_png_name(a->output);
      std::vector<std::pair<std::string, metrics::Predictions>> loaded;
      for (const auto& p : *preds) {
        const auto eq = p.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
          throw UsageError("--pred '" + p + "': expected METHOD=PREDICTIONS.csv");
        loaded.emplace_back(p.substr(0, eq), metrics::read_predictions(p.substr(eq + 1)));
      }
      const Dataset ds = read_dataset(a->dataset, light());
      metrics::OverlayRequest r;
      r.dataset = &ds;
      r.sequence = *seq;
      r.index = *index;
      r.routemaps = *routemaps;
      r.future = a->eval.future;
      for (const auto& [m, p] : loaded) r.methods.emplace_back(m, &p);
      const auto fig = metrics::overlay_figure(r);
      metrics::write_figure(a->output, fig);
      done(a->output, fig);
    });
  }
  {  // diagnostics
    auto dsets = std::make_shared<std::vector<std::string>>();
    auto what = std::make_shared<std::string>("speed");
    auto out = std::make_shared<std::string>();
    auto opts = std::make_shared<metrics::DiagnoseOptions>();
    auto turn_deg = std::make_shared<double>(15.0);
    CLI::App* c = plot->add_subcommand("diagnostics", "a diagnostic distribution per domain (see diagnose)");
    c->add_option("--dataset", *dsets, "dgkit dataset folder (repeatable)")->required();
    c->add_option("--what", *what, "speed, curvature or turns")
        ->check(CLI::IsMember({"speed", "curvature", "turns"}))
        ->capture_default_str();
    c->add_option("-o,--output", *out, "PNG to write (FILE.csv beside it)")->required();
    add_diagnose_options(c, opts.get(), turn_deg.get());
    c->callback([dsets, what, out, opts, turn_deg] {
      opts->turn_threshold_rad = *turn_deg * 3.14159265358979323846 / 180.0;
      if (std::string e = opts->check(); !e.empty()) throw UsageError(e);
      check_png_name(*out);
      std::vector<Dataset> dss;
      for (const auto& d : *dsets) dss.push_back(read_dataset(d, light()));
      std::vector<const Dataset*> ptrs;
      for (const auto& d : dss) ptrs.push_back(&d);
      const auto fig = metrics::diagnostics_figure(metrics::diagnose(ptrs, *opts), *what);
      metrics::write_figure(*out, fig);
      done(*out, fig);
    });
  }
}

}  // namespace dgkit::tools::dgeval
