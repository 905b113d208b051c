#include "dgkit/metrics/ade_json.hpp"

#include <cmath>

namespace dgkit::metrics {

namespace {

nlohmann::ordered_json num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

nlohmann::ordered_json metrics_json(const Metrics& m, bool with_ci) {
  nlohmann::ordered_json j{{"ade", num(m.ade)},
                           {"fde", num(m.fde)},
                           {"long_err", num(m.long_err)},
                           {"lat_err", num(m.lat_err)},
                           {"scored", m.scored},
                           {"skipped", m.skipped},
                           {"skipped_reasons", m.skipped_by_reason},
                           {"dx_err", num(m.dx_err)},
                           {"dy_err", num(m.dy_err)},
                           {"minade", num(m.minade)},
                           {"minfde", num(m.minfde)},
                           {"miss_rate", num(m.miss_rate)},
                           {"brier_minfde", num(m.brier_minfde)},
                           {"k", m.k}};
  nlohmann::ordered_json h = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < m.horizon_t.size(); ++i)
    h.push_back({{"t", m.horizon_t[i]}, {"err", num(m.horizon_err[i])}, {"n", m.horizon_n[i]}});
  j["by_horizon"] = std::move(h);
  if (with_ci) {
    const auto ci = [](const Interval& c) { return nlohmann::ordered_json{num(c.lo), num(c.hi)}; };
    j["ci95"] = {
        {"ade", ci(m.ade_ci)}, {"fde", ci(m.fde_ci)}, {"minade", ci(m.minade_ci)}, {"minfde", ci(m.minfde_ci)}};
    j["ci_block_s"] = num(m.ci_block_s);
  }
  return j;
}

nlohmann::ordered_json ade_json(const EvalReport& r, const EvalOptions& eo, const std::string& dataset,
                                const std::string& predictions) {
  nlohmann::ordered_json by = nlohmann::ordered_json::object();
  const bool ci = eo.bootstrap > 0;
  for (const auto& [g, m] : r.groups) by[g] = metrics_json(m, ci);
  nlohmann::ordered_json j = metrics_json(r.all, ci);
  j["group_by"] = to_string(r.by);
  j["by"] = by;
  j["frames_without_prediction"] = r.frames_without_prediction;
  j["dataset"] = dataset;
  j["predictions"] = predictions;
  j["future"] = {{"points", eo.future.points}, {"horizon_s", eo.future.horizon_s}, {"max_gap_s", eo.future.max_gap_s}};
  j["grid"] = to_string(eo.grid);
  if (eo.grid == Grid::kPaper) j["points_off_grid"] = r.points_off_grid;
  if (r.by == GroupBy::kTag) j["tags"] = {{"files", r.tags.files}, {"rows", r.tags.rows}, {"matched", r.tags.matched}};
  j["mask"] = to_string(eo.mask);
  j["minade_convention"] = to_string(eo.minade);
  j["miss"] = {{"rule", to_string(eo.miss)}, {"threshold_m", eo.miss_threshold_m}};
  if (ci)
    j["bootstrap"] = {
        {"resamples", eo.bootstrap},
        {"seed", eo.seed},
        {"interval", std::string(kIntervalMethods.name(eo.interval))},
        {"block_s", eo.block_s > 0 ? nlohmann::ordered_json(eo.block_s) : nlohmann::ordered_json("auto")}};
  return j;
}

}  // namespace dgkit::metrics
