#include "dgkit/metrics/compare.hpp"

#include <algorithm>
#include <cmath>

#include "compare_stages.hpp"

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
    throw UsageError("run '" + spec + "': expected METHOD,DATASET,PREDICTIONS.csv (or P1.csv+P2.csv+... per seed)");
  RunSpec r{std::string(parts[0]), std::string(parts[1]), {}, {}};
  for (const auto& f : text::split(parts[2], '+')) {
    if (f.empty())
      throw UsageError("run '" + spec + "': an empty predictions file name in '" + std::string(parts[2]) + "'");
    if (std::find(r.seed_files.begin(), r.seed_files.end(), f) != r.seed_files.end())
      throw UsageError("run '" + spec + "': predictions '" + std::string(f) + "' given twice");
    r.seed_files.emplace_back(f);
  }
  r.predictions = r.seed_files.front();
  return r;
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
  opts.by = opts_in.by == GroupBy::kTag ? GroupBy::kTag : GroupBy::kEnv;
  opts.tags_by_env = opts.by == GroupBy::kTag;
  ScoredRuns out;
  out.opts = opts;
  for (const auto& r : runs) {
    auto it = out.datasets.find(r.dataset);
    if (it == out.datasets.end())
      it = out.datasets.emplace(r.dataset, read_dataset(r.dataset, metrics_read_options())).first;
    const std::vector<std::string> files =
        r.seed_files.empty() ? std::vector<std::string>{r.predictions} : r.seed_files;
    std::vector<EvalReport> seeds;
    for (const auto& f : files) seeds.push_back(evaluate(it->second, read_predictions(f), opts));
    out.seeds.push_back(std::move(seeds));
    out.runs.push_back(r);
  }
  if (opts.by == GroupBy::kTag) {
    std::vector<const Dataset*> dss;
    for (const auto& [name, ds] : out.datasets) dss.push_back(&ds);
    out.tags = summarize_tags(*opts.tags, dss);
  }
  return out;
}

namespace {

// A cell per (method, domain) of every run: one seed's figures as evaluate() gave them, or the
// mean over seeds with the seed-and-block interval.
void fill_cells(const ScoredRuns& scored, TableMetric metric, CompareTable& t, std::set<std::string>& domains) {
  for (std::size_t i = 0; i < scored.runs.size(); ++i) {
    const RunSpec& r = scored.runs[i];
    if (std::find(t.methods.begin(), t.methods.end(), r.method) == t.methods.end()) t.methods.push_back(r.method);
    const std::vector<EvalReport>& seeds = scored.seeds[i];
    for (const auto& [env, m] : scored.report(i).groups) {
      std::vector<const Metrics*> per_seed;
      for (const auto& rep : seeds)
        if (const auto g = rep.groups.find(env); g != rep.groups.end()) per_seed.push_back(&g->second);
      CompareCell c = detail::seeds_cell(per_seed, metric);
      c.ci = metric_ci(m, metric);  // evaluate()'s own interval for one seed (ADE, FDE, minADE, minFDE)
      if (seeds.size() > 1 || (scored.opts.bootstrap > 0 && !std::isfinite(c.ci.lo))) {
        const auto f = detail::domain_frames(seeds, scored.datasets.at(r.dataset), env, metric);
        c.ci = detail::seeded_cell_interval(f, scored.opts, scored.opts.seed + 7919 * (i + 1));
      }
      if (!t.cells.emplace(std::make_pair(r.method, env), c).second)
        throw UsageError("compare: method '" + r.method + "' has two runs on domain '" + env +
                         "' (give a method's seeds as one run: METHOD,DATASET,P1.csv+P2.csv)");
      domains.insert(env);
    }
  }
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// How a table's intervals were drawn.
std::string table_interval_note(const EvalOptions& o) {
  const std::string n = std::to_string(o.bootstrap) + " resamples";
  if (o.interval == IntervalMethod::kIid) return "95% intervals: frames resampled one by one (iid; too narrow), " + n;
  const std::string blocks = o.block_s > 0
                                 ? "blocks of " + text::format_double(o.block_s) + " s"
                                 : "blocks of at least the horizon (" + text::format_double(o.future.horizon_s) + " s)";
  return "95% intervals: " + blocks + " within sequences, sequences as clusters, seeds resampled first; " + n;
}

// Every run's paired difference to the run of method vs on the same domain.
void fill_diffs(const ScoredRuns& scored, TableMetric metric, CompareTable& t) {
  std::map<std::string, detail::DomainFrames> ref;  // domain -> the reference's frames there
  for (std::size_t i = 0; i < scored.runs.size(); ++i)
    if (scored.runs[i].method == t.vs)
      for (const auto& [env, m] : scored.report(i).groups)
        ref[env] = detail::domain_frames(scored.seeds[i], scored.datasets.at(scored.runs[i].dataset), env, metric);
  for (std::size_t i = 0; i < scored.runs.size(); ++i) {
    const RunSpec& r = scored.runs[i];
    if (r.method == t.vs) continue;
    for (const auto& [env, m] : scored.report(i).groups) {
      const auto b = ref.find(env);
      if (b == ref.end()) continue;
      auto a = detail::domain_frames(scored.seeds[i], scored.datasets.at(r.dataset), env, metric);
      t.diffs[{r.method, env}] =
          detail::paired_diff(std::move(a), b->second, scored.opts, scored.opts.seed + 104729 * (i + 1));
    }
  }
}

}  // namespace

CompareTable make_table(const ScoredRuns& scored, TableMetric metric, const std::set<std::string>& train_domains,
                        const std::string& vs) {
  CompareTable t;
  t.metric = std::string(kTableMetrics.name(metric));
  t.train_domains = train_domains;
  std::set<std::string> domains;
  fill_cells(scored, metric, t, domains);
  if (scored.opts.tags_by_env)  // the columns ENV/TAG of a training environment are training domains
    for (const auto& d : domains)
      if (train_domains.contains(d.substr(0, d.rfind('/')))) t.train_domains.insert(d);
  t.domains.assign(domains.begin(), domains.end());
  if (scored.opts.bootstrap > 0) t.interval = table_interval_note(scored.opts);
  if (vs.empty()) return t;
  if (std::find(t.methods.begin(), t.methods.end(), vs) == t.methods.end())
    throw OptionError("vs", vs, "expected one of the runs' methods (" + joined(t.methods) + ")");
  t.vs = vs;
  fill_diffs(scored, metric, t);
  return t;
}

CompareTable make_table(const ScoredRuns& scored, const std::string& metric, const std::set<std::string>& train_domains,
                        const std::string& vs) {
  return make_table(scored, parse_table_metric(metric), train_domains, vs);
}

CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts, TableMetric metric,
                          const std::set<std::string>& train_domains, const std::string& vs) {
  if (runs.empty()) throw UsageError("compare: give at least one run METHOD,DATASET,PREDICTIONS.csv");
  return make_table(score_runs(runs, opts), metric, train_domains, vs);
}

CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts, const std::string& metric,
                          const std::set<std::string>& train_domains, const std::string& vs) {
  return compare_runs(runs, opts, parse_table_metric(metric), train_domains, vs);
}

}  // namespace dgkit::metrics
