// dgeval: score trajectory predictions on a dgkit dataset (docs/dgeval.md).
//   dgeval --ade --dataset DIR --pred PRED.csv [--by env|sequence] [--format table|json|csv]
//   dgeval --ade --dataset DIR --baseline cv
//   dgeval predict --baseline cv --dataset DIR -o PRED.csv
#include <cmath>
#include <cstdio>
#include <iostream>

#include "../common/cli.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/metrics/ade.hpp"

namespace dgkit::tools::dgeval {

namespace {

struct Args {
  bool ade = false;
  std::string dataset;
  std::string pred;
  std::string baseline;
  std::string by = "none";
  std::string format = "table";
  std::string output;
  metrics::EvalOptions eval;
};

nlohmann::ordered_json metrics_json(const metrics::Metrics& m) {
  const auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  return {{"ade", num(m.ade)},
          {"fde", num(m.fde)},
          {"long_err", num(m.long_err)},
          {"lat_err", num(m.lat_err)},
          {"scored", m.scored},
          {"skipped", m.skipped},
          {"skipped_reasons", m.skipped_by_reason}};
}

std::string fmt_m(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

std::string render(const Args& a, const metrics::EvalReport& r, const std::string& pred_name) {
  std::vector<std::pair<std::string, const metrics::Metrics*>> rows{{"all", &r.all}};
  for (const auto& [g, m] : r.groups) rows.emplace_back(to_string(r.by) + "=" + g, &m);
  if (a.format == "json") {
    nlohmann::ordered_json by = nlohmann::ordered_json::object();
    for (const auto& [g, m] : r.groups) by[g] = metrics_json(m);
    nlohmann::ordered_json j = metrics_json(r.all);
    j["group_by"] = to_string(r.by);
    j["by"] = by;
    j["frames_without_prediction"] = r.frames_without_prediction;
    j["dataset"] = a.dataset;
    j["predictions"] = pred_name;
    j["future"] = {{"points", a.eval.future.points},
                   {"horizon_s", a.eval.future.horizon_s},
                   {"max_gap_s", a.eval.future.max_gap_s}};
    j["mask"] = "valid";
    return j.dump(2) + "\n";
  }
  if (a.format == "csv") {
    std::string out = "group,ade,fde,long_err,lat_err,scored,skipped\n";
    for (const auto& [g, m] : rows)
      out += g + "," + (std::isfinite(m->ade) ? text::format_double(m->ade) : "") + "," +
             (std::isfinite(m->fde) ? text::format_double(m->fde) : "") + "," +
             (std::isfinite(m->long_err) ? text::format_double(m->long_err) : "") + "," +
             (std::isfinite(m->lat_err) ? text::format_double(m->lat_err) : "") + "," +
             std::to_string(m->scored) + "," + std::to_string(m->skipped) + "\n";
    return out;
  }
  std::string out = "dgeval ADE: " + pred_name + " on " + a.dataset + "\n";
  out += "future: " + std::to_string(a.eval.future.points) + " points over " +
         text::format_double(a.eval.future.horizon_s) + " s; mask: valid points; metres\n\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-28s %8s %8s %8s %8s %8s %8s\n", "group", "ADE", "FDE",
                "long", "lat", "scored", "skipped");
  out += buf;
  for (const auto& [g, m] : rows) {
    std::snprintf(buf, sizeof buf, "%-28s %8s %8s %8s %8s %8lld %8lld\n", g.c_str(),
                  fmt_m(m->ade).c_str(), fmt_m(m->fde).c_str(), fmt_m(m->long_err).c_str(),
                  fmt_m(m->lat_err).c_str(), static_cast<long long>(m->scored),
                  static_cast<long long>(m->skipped));
    out += buf;
  }
  for (const auto& [why, n] : r.all.skipped_by_reason)
    out += "skipped: " + std::to_string(n) + " " + why +
           (why == "future_incomplete" ? " (final point past the sequence end or in a gap)" : "") + "\n";
  if (r.frames_without_prediction > 0)
    out += "frames without a prediction: " + std::to_string(r.frames_without_prediction) + "\n";
  return out;
}

void check_common(const Args& a) {
  if (std::string e = a.eval.check(); !e.empty()) throw UsageError(e);
  if (!a.baseline.empty() && a.baseline != "cv")
    throw UsageError("--baseline: expected 'cv' (constant velocity), got '" + a.baseline + "'");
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
    throw UsageError("--ade needs exactly one of --pred FILE or --baseline cv");
  metrics::EvalOptions eo = a.eval;
  if (!metrics::parse_group_by(a.by, eo.by))
    throw UsageError("--by: expected env, sequence or none, got '" + a.by + "'");
  const Dataset ds = load(a);
  const metrics::Predictions preds = a.pred.empty()
                                         ? metrics::predict_constant_velocity(ds, eo.future)
                                         : metrics::read_predictions(a.pred);
  const auto report = metrics::evaluate(ds, preds, eo);
  emit(a.output, render(a, report, a.pred.empty() ? "baseline cv" : a.pred));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dgeval: score trajectory predictions against dgkit ground-truth futures", "dgeval"};
  app.set_version_flag("--version", kVersion);
  auto a = std::make_shared<Args>();
  const auto add_future = [&](CLI::App* c) {
    c->add_option("--points", a->eval.future.points, "query times per frame")->capture_default_str();
    c->add_option("--horizon", a->eval.future.horizon_s, "last query time (s)")->capture_default_str();
    c->add_option("--max-gap", a->eval.future.max_gap_s,
                  "no ground truth inside a longer gap between frames (s)")
        ->capture_default_str();
  };
  app.add_flag("--ade", a->ade, "ADE/FDE and longitudinal/lateral error of --pred or --baseline");
  app.add_option("--dataset", a->dataset, "dgkit dataset folder");
  app.add_option("--pred", a->pred, "predictions CSV (docs/predictions.md)");
  app.add_option("--baseline", a->baseline, "score a built-in predictor instead: cv");
  app.add_option("--by", a->by, "also per group: env, sequence or none")->capture_default_str();
  app.add_option("--format", a->format, "table, json or csv")
      ->check(CLI::IsMember({"table", "json", "csv"}))
      ->capture_default_str();
  app.add_option("--t-tolerance", a->eval.t_tolerance_s,
                 "a predicted t must match a query time this closely (s)")
      ->capture_default_str();
  app.add_option("-o,--output", a->output, "write the report here instead of stdout");
  add_future(&app);

  CLI::App* predict = app.add_subcommand("predict", "write the predictions of a built-in baseline");
  auto p = std::make_shared<Args>();
  predict->add_option("--baseline", p->baseline, "cv (constant velocity)")->required();
  predict->add_option("--dataset", p->dataset, "dgkit dataset folder")->required();
  predict->add_option("-o,--output", p->output, "predictions CSV to write")->required();
  predict->add_option("--points", p->eval.future.points, "query times per frame")->capture_default_str();
  predict->add_option("--horizon", p->eval.future.horizon_s, "last query time (s)")->capture_default_str();
  predict->callback([p] {
    check_common(*p);
    const Dataset ds = load(*p);
    const auto preds = metrics::predict_constant_velocity(ds, p->eval.future);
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
