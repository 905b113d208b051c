#include "dgkit/metrics/compare.hpp"

#include <algorithm>
#include <cmath>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::metrics {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += ch;
    }
  }
  return out;
}

RunSpec parse_run_spec(const std::string& spec) {
  const auto parts = text::split(spec, ',');
  if (parts.size() != 3 || parts[0].empty() || parts[1].empty() || parts[2].empty())
    throw UsageError("run '" + spec + "': expected METHOD,DATASET,PREDICTIONS.csv");
  return {std::string(parts[0]), std::string(parts[1]), std::string(parts[2])};
}

std::string metric_title(TableMetric metric) {
  switch (metric) {
    case TableMetric::kAde: return "ADE [m]";
    case TableMetric::kFde: return "FDE [m]";
    case TableMetric::kLongErr: return "longitudinal error [m]";
    case TableMetric::kLatErr: return "lateral error [m]";
    case TableMetric::kMinade: return "minADE_k [m]";
    case TableMetric::kMinfde: return "minFDE_k [m]";
    case TableMetric::kMissRate: return "miss rate";
    case TableMetric::kBrierMinfde: return "brier-minFDE [m]";
  }
  return std::string(kTableMetrics.name(metric));
}

double metric_value(const Metrics& m, TableMetric metric) {
  switch (metric) {
    case TableMetric::kAde: return m.ade;
    case TableMetric::kFde: return m.fde;
    case TableMetric::kLongErr: return m.long_err;
    case TableMetric::kLatErr: return m.lat_err;
    case TableMetric::kMinade: return m.minade;
    case TableMetric::kMinfde: return m.minfde;
    case TableMetric::kMissRate: return m.miss_rate;
    case TableMetric::kBrierMinfde: return m.brier_minfde;
  }
  return Metrics::kNaN;
}

Interval metric_ci(const Metrics& m, TableMetric metric) {
  switch (metric) {
    case TableMetric::kAde: return m.ade_ci;
    case TableMetric::kFde: return m.fde_ci;
    case TableMetric::kMinade: return m.minade_ci;
    case TableMetric::kMinfde: return m.minfde_ci;
    default: return {};
  }
}

TableMetric parse_table_metric(const std::string& name, const std::string& field) {
  TableMetric m;
  if (!kTableMetrics.parse(name, m)) throw OptionError(field, name, "expected " + kTableMetrics.choices());
  return m;
}

bool is_table_metric(const std::string& metric) {
  TableMetric m;
  return kTableMetrics.parse(metric, m);
}

double metric_value(const Metrics& m, const std::string& metric) {
  TableMetric t;
  return kTableMetrics.parse(metric, t) ? metric_value(m, t) : Metrics::kNaN;
}

Interval metric_ci(const Metrics& m, const std::string& metric) {
  TableMetric t;
  return kTableMetrics.parse(metric, t) ? metric_ci(m, t) : Interval{};
}

std::string CompareTable::best(const std::string& domain) const {
  std::string who;
  double v = INFINITY;
  for (const auto& m : methods) {
    const auto it = cells.find({m, domain});
    if (it != cells.end() && std::isfinite(it->second.value) && it->second.value < v) {
      v = it->second.value;
      who = m;
    }
  }
  return who;
}

ScoredRuns score_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts_in) {
  if (runs.empty()) throw UsageError("give at least one run METHOD,DATASET,PREDICTIONS.csv");
  EvalOptions opts = opts_in;
  opts.by = GroupBy::kEnv;
  ScoredRuns out;
  for (const auto& r : runs) {
    auto it = out.datasets.find(r.dataset);
    if (it == out.datasets.end())
      it = out.datasets.emplace(r.dataset, read_dataset(r.dataset, metrics_read_options())).first;
    out.reports.push_back(evaluate(it->second, read_predictions(r.predictions), opts));
    out.runs.push_back(r);
  }
  return out;
}

CompareTable make_table(const ScoredRuns& scored, TableMetric metric, const std::set<std::string>& train_domains) {
  CompareTable t;
  t.metric = std::string(kTableMetrics.name(metric));
  t.train_domains = train_domains;
  std::set<std::string> domains;
  for (std::size_t i = 0; i < scored.runs.size(); ++i) {
    const RunSpec& r = scored.runs[i];
    if (std::find(t.methods.begin(), t.methods.end(), r.method) == t.methods.end()) t.methods.push_back(r.method);
    for (const auto& [env, m] : scored.reports[i].groups) {
      if (!t.cells
               .emplace(std::make_pair(r.method, env),
                        CompareCell{metric_value(m, metric), metric_ci(m, metric), m.scored})
               .second)
        throw UsageError("compare: method '" + r.method + "' has two runs on domain '" + env + "'");
      domains.insert(env);
    }
  }
  t.domains.assign(domains.begin(), domains.end());
  return t;
}

CompareTable make_table(const ScoredRuns& scored, const std::string& metric,
                        const std::set<std::string>& train_domains) {
  return make_table(scored, parse_table_metric(metric), train_domains);
}

CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts, TableMetric metric,
                          const std::set<std::string>& train_domains) {
  if (runs.empty()) throw UsageError("compare: give at least one run METHOD,DATASET,PREDICTIONS.csv");
  return make_table(score_runs(runs, opts), metric, train_domains);
}

CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts, const std::string& metric,
                          const std::set<std::string>& train_domains) {
  return compare_runs(runs, opts, parse_table_metric(metric), train_domains);
}

}  // namespace dgkit::metrics
