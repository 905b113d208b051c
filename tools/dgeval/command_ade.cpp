// dgeval ade (and its alias, the top-level --ade): ADE/FDE and longitudinal/lateral error of
// predictions or a baseline (docs/dgeval.md); the metric options every scoring command shares.
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/ade_report.hpp"

namespace dgkit::tools::dgeval {

double turn_threshold_rad(double turn_deg) {
  if (!(turn_deg > 0.0) || !std::isfinite(turn_deg))
    throw OptionError("turn_deg", text::format_double(turn_deg), "expected a positive angle");
  return turn_deg * std::numbers::pi / 180.0;
}

metrics::EvalOptions eval_options(const MetricArgs& a) {
  metrics::EvalOptions eo = a.eval;
  eo.turn_threshold_rad = turn_threshold_rad(a.turn_deg);
  if (eo.by == metrics::GroupBy::kTag && a.tag_files.empty())
    throw UsageError("--by tag needs --tags FILE (a CSV with the columns sequence, tag and index or t_ns)");
  if (eo.by != metrics::GroupBy::kTag && !a.tag_files.empty()) throw UsageError("--tags needs --by tag");
  if (!a.tag_files.empty()) eo.tags = std::make_shared<const metrics::TagTable>(metrics::read_tags(a.tag_files));
  throw_if_invalid(eo.check());
  return eo;
}

void add_tags_option(CLI::App* c, MetricArgs* a) {
  c->add_option("--tags", a->tag_files,
                "--by tag: a CSV of frame tags, columns sequence, tag and index or t_ns (others ignored; "
                "repeatable)");
}

void warn_unmatched_tags(const metrics::TagSummary& s, const std::string& what) {
  if (const std::string w = metrics::unmatched_tags_warning(s, what); !w.empty())
    std::cerr << "dgeval: warning: " << w << "\n";
}

void check_accel_window(double accel_window_s) {
  if (std::string e = accel_window_rule(accel_window_s); !e.empty())
    throw OptionError("accel_window_s", text::format_double(accel_window_s), e);
}

void add_eval_options(CLI::App* c, MetricArgs* a) {
  add_enum(c, "--mask", a->eval.mask, metrics::kMasks,
           "invalid ground-truth points: valid (skip them) or l5kit (count as 0)");
  add_enum(c, "--minade", a->eval.minade, metrics::kMinAdes,
           "minADE_k convention: argoverse (mode of min FDE) or nuscenes (min ADE)");
  add_enum(c, "--miss", a->eval.miss, metrics::kMisses,
           "miss rule: fde (best final error) or max (best max point error)");
  c->add_option("--miss-threshold", a->eval.miss_threshold_m, "miss threshold (m)")->capture_default_str();
  name_flag("miss_threshold_m", "--miss-threshold");
  c->add_option("--turn-deg", a->turn_deg,
                "--by turn: heading change over the horizon above which a frame is a left/right turn (deg)")
      ->capture_default_str();
  name_flag("turn_deg", "--turn-deg");
  c->add_option("--bootstrap", a->eval.bootstrap, "bootstrap resamples for 95 % intervals (0: none)")
      ->capture_default_str();
  name_flag("bootstrap", "--bootstrap");
  c->add_option("--seed", a->eval.seed, "bootstrap seed")->capture_default_str();
  add_enum(c, "--interval", a->eval.interval, metrics::kIntervalMethods,
           "bootstrap: block (contiguous blocks within sequences, sequences as clusters) or iid (frames one by one; "
           "too narrow on correlated frames)");
  c->add_option("--block-s", a->eval.block_s,
                "block length of --interval block (s); 0: the horizon or longer, automatic")
      ->capture_default_str();
  name_flag("block_s", "--block-s");
  add_enum(
      c, "--grid", a->eval.grid, metrics::kGrids,
      "query times scored: dgkit (t = 3k/16 s, k = 1..16) or paper (the authors' code: k = 0..15, t = 0 included)");
  c->add_option("--t-tolerance", a->eval.t_tolerance_s, "a predicted t must match a query time this closely (s)")
      ->capture_default_str();
  name_flag("t_tolerance_s", "--t-tolerance");
  c->add_option("--points", a->eval.future.points, "query times per frame")->capture_default_str();
  c->add_option("--horizon", a->eval.future.horizon_s, "last query time (s)")->capture_default_str();
  c->add_option("--max-gap", a->eval.future.max_gap_s, "no ground truth inside a longer gap between frames (s)")
      ->capture_default_str();
}

void add_ade_options(CLI::App* c, AdeArgs* a) {
  c->add_option("--dataset", a->dataset, "dgkit dataset folder");
  c->add_option("--pred", a->pred, "predictions CSV (docs/dgeval.md)");
  a->baseline_flag =
      add_enum(c, "--baseline", a->baseline, metrics::kBaselines, "score a built-in predictor instead: cv or ca")
          ->default_str("");
  c->add_option("--accel-window", a->accel_window_s, "ca: the past window of the acceleration (s)")
      ->capture_default_str();
  name_flag("accel_window_s", "--accel-window");
  add_enum(c, "--by", a->metric.eval.by, metrics::kGroupBys,
           "also per group: env, sequence, turn, tag (--tags) or none");
  add_tags_option(c, &a->metric);
  add_eval_options(c, &a->metric);
  add_enum(c, "--format", a->format, metrics::kAdeFormats, "text (also: table), json or csv");
  c->add_option("-o,--output", a->output, "write the report here instead of stdout");
}

void run_ade(const AdeArgs& a, const std::string& mode) {
  const metrics::EvalOptions eo = eval_options(a.metric);
  check_accel_window(a.accel_window_s);
  const bool baseline = a.baseline_flag->count() > 0;
  if (a.pred.empty() == !baseline) throw UsageError(mode + " needs exactly one of --pred FILE or --baseline cv|ca");
  const Dataset ds = read_dataset(a.dataset, metrics::metrics_read_options());
  const metrics::Predictions preds = baseline ? metrics::predict_baseline(ds, a.baseline, eo.future, a.accel_window_s)
                                              : metrics::read_predictions(a.pred);
  const auto report = metrics::evaluate(ds, preds, eo);
  if (eo.by == metrics::GroupBy::kTag) warn_unmatched_tags(report.tags, "the dataset");
  const std::string name = baseline ? "baseline " + std::string(metrics::kBaselines.name(a.baseline)) : a.pred;
  emit(a.output, metrics::render_ade(report, eo, a.format, a.dataset, name));
}

void add_ade(CLI::App& app) {
  auto a = std::make_shared<AdeArgs>();
  CLI::App* c = app.add_subcommand("ade", "ADE/FDE and longitudinal/lateral error of --pred or --baseline");
  add_ade_options(c, a.get());
  c->get_option("--dataset")->required();
  c->callback([a] { run_ade(*a, "ade"); });
}

}  // namespace dgkit::tools::dgeval
