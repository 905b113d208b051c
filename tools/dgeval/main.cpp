// dgeval: score trajectory predictions on a dgkit dataset (docs/dgeval.md).
//   dgeval --ade --dataset DIR --pred PRED.csv [--by env|sequence] [--format table|json|csv]
//   dgeval --ade --dataset DIR --baseline cv
//   dgeval predict --baseline cv --dataset DIR -o PRED.csv
//   dgeval compare METHOD,DATASET,PRED.csv... [--metric ade] [--train-env ENV] [--format text|md|csv|json|latex]
//   dgeval plot horizon|domains|overlay|diagnostics ... -o FILE.png   (command_plot.cpp)
//   dgeval report METHOD,DATASET,PRED.csv[,CONFIG.json]... -o report.html   (command_report.cpp)
//   dgeval diagnose --dataset DIR... [--format text|json|csv]   (command_diagnose.cpp)
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "../common/cli.hpp"
#include "common.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/ade_json.hpp"
#include "dgkit/metrics/compare.hpp"

namespace dgkit::tools::dgeval {

namespace {

std::string fmt_m(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string render(const Args& a, const metrics::EvalOptions& eo, const metrics::EvalReport& r,
                   const std::string& pred_name) {
  std::vector<std::pair<std::string, const metrics::Metrics*>> rows{{"all", &r.all}};
  for (const auto& [g, m] : r.groups) rows.emplace_back(to_string(r.by) + "=" + g, &m);
  if (a.format == "json") return metrics::ade_json(r, eo, a.dataset, pred_name).dump(2) + "\n";
  if (a.format == "csv") {
    const auto f = [](double v) { return std::isfinite(v) ? text::format_double(v) : std::string(); };
    std::string out =
        "group,ade,fde,long_err,lat_err,scored,skipped,minade,minfde,miss_rate,brier_minfde,k";
    if (eo.bootstrap > 0) out += ",ade_lo,ade_hi,fde_lo,fde_hi";
    out += "\n";
    for (const auto& [g, m] : rows) {
      out += g + "," + f(m->ade) + "," + f(m->fde) + "," + f(m->long_err) + "," + f(m->lat_err) +
             "," + std::to_string(m->scored) + "," + std::to_string(m->skipped) + "," +
             f(m->minade) + "," + f(m->minfde) + "," + f(m->miss_rate) + "," + f(m->brier_minfde) +
             "," + std::to_string(m->k);
      if (eo.bootstrap > 0)
        out += "," + f(m->ade_ci.lo) + "," + f(m->ade_ci.hi) + "," + f(m->fde_ci.lo) + "," + f(m->fde_ci.hi);
      out += "\n";
    }
    return out;
  }
  std::string out = "dgeval ADE: " + pred_name + " on " + a.dataset + "\n";
  out += "future: " + std::to_string(eo.future.points) + " points over " +
         text::format_double(eo.future.horizon_s) + " s; mask: " + to_string(eo.mask) +
         (eo.mask == metrics::Mask::kValid ? " (mean over valid points)" : " (invalid points count as 0)") +
         "; metres\n\n";
  const bool multi = r.all.k > 1;
  const bool ci = eo.bootstrap > 0;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-28s %8s %8s %8s %8s %8s %8s", "group", "ADE", "FDE",
                "long", "lat", "scored", "skipped");
  out += buf;
  if (multi) {
    std::snprintf(buf, sizeof buf, " %8s %8s %8s %8s", "minADE", "minFDE", "miss", "brierFDE");
    out += buf;
  }
  if (ci) out += "  ADE 95% CI       FDE 95% CI";
  out += "\n";
  for (const auto& [g, m] : rows) {
    std::snprintf(buf, sizeof buf, "%-28s %8s %8s %8s %8s %8lld %8lld\n", g.c_str(),
                  fmt_m(m->ade).c_str(), fmt_m(m->fde).c_str(), fmt_m(m->long_err).c_str(),
                  fmt_m(m->lat_err).c_str(), static_cast<long long>(m->scored),
                  static_cast<long long>(m->skipped));
    out.append(buf, std::strlen(buf) - 1);
    if (multi) {
      std::snprintf(buf, sizeof buf, " %8s %8s %8s %8s", fmt_m(m->minade).c_str(), fmt_m(m->minfde).c_str(),
                    fmt_m(m->miss_rate).c_str(), fmt_m(m->brier_minfde).c_str());
      out += buf;
    }
    if (ci) {
      std::snprintf(buf, sizeof buf, "  [%s, %s]  [%s, %s]", fmt_m(m->ade_ci.lo).c_str(),
                    fmt_m(m->ade_ci.hi).c_str(), fmt_m(m->fde_ci.lo).c_str(), fmt_m(m->fde_ci.hi).c_str());
      out += buf;
    }
    out += "\n";
  }
  if (multi)
    out += "k = " + std::to_string(r.all.k) + " modes; minADE: " + a.minade + "; miss: " + a.miss +
           " > " + text::format_double(eo.miss_threshold_m) + " m\n";
  for (const auto& [why, n] : r.all.skipped_by_reason)
    out += "skipped: " + std::to_string(n) + " " + why +
           (why == "future_incomplete" ? " (final point past the sequence end or in a gap)" : "") + "\n";
  if (r.frames_without_prediction > 0)
    out += "frames without a prediction: " + std::to_string(r.frames_without_prediction) + "\n";
  return out;
}

Dataset load(const Args& a) {
  ReadOptions ro;
  ro.verify_checksums = false;  // metrics need frames.csv only (its checksum is verified)
  ro.check_images = false;
  return read_dataset(a.dataset, ro);
}

void run_ade(const Args& a) {
  check_common(a);
  if (a.pred.empty() == a.baseline.empty())
    throw UsageError("--ade needs exactly one of --pred FILE or --baseline cv|ca");
  const metrics::EvalOptions eo = to_eval_options(a);
  const Dataset ds = load(a);
  const metrics::Predictions preds = a.pred.empty()
                                         ? metrics::predict_baseline(ds, a.baseline, eo.future, a.accel_window_s)
                                         : metrics::read_predictions(a.pred);
  const auto report = metrics::evaluate(ds, preds, eo);
  emit(a.output, render(a, eo, report, a.pred.empty() ? "baseline " + a.baseline : a.pred));
}

}  // namespace

void check_common(const Args& a) {
  if (std::string e = a.eval.check(); !e.empty()) throw UsageError(e);
  if (!a.baseline.empty() && !metrics::is_baseline(a.baseline))
    throw UsageError("--baseline: expected " + std::string(metrics::kBaselineNames) + ", got '" + a.baseline + "'");
  if (std::string e = accel_window_rule(a.accel_window_s); !e.empty())
    throw UsageError("--accel-window " + std::to_string(a.accel_window_s) + ": " + e);
}

metrics::EvalOptions to_eval_options(const Args& a) {
  metrics::EvalOptions eo = a.eval;
  if (!metrics::parse_group_by(a.by, eo.by))
    throw UsageError("--by: expected env, sequence, turn or none, got '" + a.by + "'");
  if (!metrics::parse_mask(a.mask, eo.mask))
    throw UsageError("--mask: expected valid or l5kit, got '" + a.mask + "'");
  eo.minade = a.minade == "nuscenes" ? metrics::MinAde::kNuscenes : metrics::MinAde::kArgoverse;
  eo.miss = a.miss == "max" ? metrics::Miss::kMax : metrics::Miss::kFde;
  eo.turn_threshold_rad = a.turn_deg * 3.14159265358979323846 / 180.0;
  return eo;
}

// Options that shape the metrics, shared by --ade and compare.
void add_eval_options(CLI::App* c, Args* a) {
  c->add_option("--mask", a->mask, "invalid ground-truth points: valid (skip them) or l5kit (count as 0)")
      ->capture_default_str();
  c->add_option("--minade", a->minade, "minADE_k convention: argoverse (mode of min FDE) or nuscenes (min ADE)")
      ->check(CLI::IsMember({"argoverse", "nuscenes"}))
      ->capture_default_str();
  c->add_option("--miss", a->miss, "miss rule: fde (best final error) or max (best max point error)")
      ->check(CLI::IsMember({"fde", "max"}))
      ->capture_default_str();
  c->add_option("--miss-threshold", a->eval.miss_threshold_m, "miss threshold (m)")->capture_default_str();
  c->add_option("--turn-deg", a->turn_deg,
                "--by turn: heading change over the horizon above which a frame is a left/right turn (deg)")
      ->capture_default_str();
  c->add_option("--bootstrap", a->eval.bootstrap, "bootstrap resamples for 95 % intervals (0: none)")
      ->capture_default_str();
  c->add_option("--seed", a->eval.seed, "bootstrap seed")->capture_default_str();
  c->add_option("--t-tolerance", a->eval.t_tolerance_s,
                "a predicted t must match a query time this closely (s)")
      ->capture_default_str();
  c->add_option("--points", a->eval.future.points, "query times per frame")->capture_default_str();
  c->add_option("--horizon", a->eval.future.horizon_s, "last query time (s)")->capture_default_str();
  c->add_option("--max-gap", a->eval.future.max_gap_s,
                "no ground truth inside a longer gap between frames (s)")
      ->capture_default_str();
}

void add_compare(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto runs = std::make_shared<std::vector<std::string>>();
  auto train = std::make_shared<std::vector<std::string>>();
  auto metric = std::make_shared<std::string>("ade");
  CLI::App* c = app.add_subcommand(
      "compare", "cross-domain table: methods x test domains (environments), best per column marked");
  c->add_option("runs", *runs, "runs as METHOD,DATASET,PREDICTIONS.csv")->required();
  c->add_option("--metric", *metric,
                "ade, fde, long_err, lat_err, minade, minfde, miss_rate or brier_minfde")
      ->capture_default_str();
  c->add_option("--train-env", *train, "training domain(s), marked in the table (repeatable)");
  c->add_option("--format", a->format, "text, md, csv, json or latex")
      ->check(CLI::IsMember({"text", "md", "csv", "json", "latex"}))
      ->default_val("text");
  c->add_option("-o,--output", a->output, "write the table here instead of stdout");
  add_eval_options(c, a.get());
  c->callback([a, runs, train, metric] {
    check_common(*a);
    metrics::EvalOptions eo = to_eval_options(*a);
    std::vector<metrics::RunSpec> specs;
    for (const auto& r : *runs) specs.push_back(metrics::parse_run_spec(r));
    const auto table = metrics::compare_runs(specs, eo, *metric, {train->begin(), train->end()});
    emit(a->output, metrics::render_table(table, a->format));
  });
}

int main(int argc, char** argv) {
  CLI::App app{"dgeval: score trajectory predictions against dgkit ground-truth futures", "dgeval"};
  app.set_version_flag("--version", kVersion);
  auto a = std::make_shared<Args>();
  app.add_flag("--ade", a->ade, "ADE/FDE and longitudinal/lateral error of --pred or --baseline");
  app.add_option("--dataset", a->dataset, "dgkit dataset folder");
  app.add_option("--pred", a->pred, "predictions CSV (docs/dgeval.md)");
  app.add_option("--baseline", a->baseline, "score a built-in predictor instead: cv or ca");
  app.add_option("--accel-window", a->accel_window_s, "ca: the past window of the acceleration (s)")
      ->capture_default_str();
  app.add_option("--by", a->by, "also per group: env, sequence, turn or none")->capture_default_str();
  add_eval_options(&app, a.get());
  app.add_option("--format", a->format, "table, json or csv")
      ->check(CLI::IsMember({"table", "json", "csv"}))
      ->capture_default_str();
  app.add_option("-o,--output", a->output, "write the report here instead of stdout");
  add_compare(app);
  add_plot(app);
  add_report(app);
  add_diagnose(app);

  CLI::App* predict = app.add_subcommand("predict", "write the predictions of a built-in baseline");
  auto p = std::make_shared<Args>();
  predict->add_option("--baseline", p->baseline, metrics::kBaselineNames)->required();
  predict->add_option("--accel-window", p->accel_window_s, "ca: the past window of the acceleration (s)")
      ->capture_default_str();
  predict->add_option("--dataset", p->dataset, "dgkit dataset folder")->required();
  predict->add_option("-o,--output", p->output, "predictions CSV to write")->required();
  predict->add_option("--points", p->eval.future.points, "query times per frame")->capture_default_str();
  predict->add_option("--horizon", p->eval.future.horizon_s, "last query time (s)")->capture_default_str();
  predict->callback([p] {
    check_common(*p);
    const Dataset ds = load(*p);
    const auto preds = metrics::predict_baseline(ds, p->baseline, p->eval.future, p->accel_window_s);
    metrics::write_predictions(p->output, preds);
    std::size_t rows = 0;
    for (const auto& s : preds.samples) rows += s.points.size();
    std::cout << "wrote " << preds.samples.size() << " predicted frames (" << rows << " rows) to "
              << p->output << "\n";
  });
  app.require_subcommand(0, 1);
  app.final_callback([a, &app] {
    if (!app.get_subcommands().empty()) return;
    if (!a->ade) throw UsageError("nothing to do: give --ade (or a subcommand; see --help)");
    if (a->dataset.empty()) throw UsageError("--ade needs --dataset DIR");
    run_ade(*a);
  });
  return run_app(app, argc, argv);
}

}  // namespace dgkit::tools::dgeval

int main(int argc, char** argv) { return dgkit::tools::dgeval::main(argc, argv); }
