#pragma once
// Cross-domain comparison tables (the paper's Table I shape): rows are methods, columns are
// the test domains (environment labels), the training domain marked, the best per column
// marked. Rendered as text, Markdown, CSV, JSON and LaTeX (booktabs).
#include <map>
#include <set>
#include <string>
#include <vector>

#include "dgkit/core/enum_table.hpp"
#include "dgkit/metrics/ade.hpp"

namespace dgkit::metrics {

// What a table's columns can be: environments, or environment and tag ("ENV/TAG", with tags).
inline constexpr auto kTableGroupBys = make_enum_table<GroupBy>({{GroupBy::kEnv, "env"}, {GroupBy::kTag, "tag"}});

// One scored run: predictions of a method on a dataset, one file per training seed.
struct RunSpec {
  std::string method;
  std::string dataset;                  // dataset folder
  std::string predictions;              // predictions CSV (the first seed's)
  std::vector<std::string> seed_files;  // every seed's predictions CSV, predictions first
};

// Parses "METHOD,DATASET,PREDICTIONS.csv" or, one file per seed, "METHOD,DATASET,P1.csv+P2.csv+...";
// throws UsageError naming the spec.
RunSpec parse_run_spec(const std::string& spec);

// The metrics a table can show (lower is better for all).
enum class TableMetric { kAde, kFde, kLongErr, kLatErr, kMinade, kMinfde, kMissRate, kBrierMinfde };
inline constexpr auto kTableMetrics = make_enum_table<TableMetric>({{TableMetric::kAde, "ade"},
                                                                    {TableMetric::kFde, "fde"},
                                                                    {TableMetric::kLongErr, "long_err"},
                                                                    {TableMetric::kLatErr, "lat_err"},
                                                                    {TableMetric::kMinade, "minade"},
                                                                    {TableMetric::kMinfde, "minfde"},
                                                                    {TableMetric::kMissRate, "miss_rate"},
                                                                    {TableMetric::kBrierMinfde, "brier_minfde"}});
// Its caption and axis title ("ADE [m]", "miss rate").
std::string metric_title(TableMetric metric);
double metric_value(const Metrics& m, TableMetric metric);
Interval metric_ci(const Metrics& m, TableMetric metric);  // NaN for the metrics without intervals
// A kTableMetrics name; OptionError "FIELD = NAME: expected ade, fde, ..." otherwise.
TableMetric parse_table_metric(const std::string& name, const std::string& field = "metric");
// By name (NaN for a name that is no table metric).
bool is_table_metric(const std::string& metric);
double metric_value(const Metrics& m, const std::string& metric);
Interval metric_ci(const Metrics& m, const std::string& metric);

// A method on a domain: with several seeds the value is the mean over seeds, seed_sd their sd,
// and the interval resamples the seeds, then blocks of frames (bootstrap.hpp).
struct CompareCell {
  double value = Metrics::kNaN;
  Interval ci;
  std::int64_t scored = 0;
  int seeds = 1;
  double seed_sd = Metrics::kNaN;  // sample sd over seeds (NaN with one)
};

// A method minus the reference method (--vs) on a domain: both sides' means over seeds on the
// frames both scored, with a paired interval (the same resampled frames for both).
struct DiffCell {
  double value = Metrics::kNaN;
  Interval ci;
  std::int64_t frames = 0;  // frames in common
  // The interval lies wholly above or below 0.
  bool excludes_zero() const { return ci.lo > 0 || ci.hi < 0; }
};

struct CompareTable {
  std::string metric;                                                // a kTableMetrics name, e.g. "ade"
  std::vector<std::string> methods;                                  // in order of first appearance
  std::vector<std::string> domains;                                  // sorted environment labels
  std::set<std::string> train_domains;                               // marked columns
  std::map<std::pair<std::string, std::string>, CompareCell> cells;  // (method, domain)
  std::string vs;                                                    // the reference method of diffs ("" none)
  std::map<std::pair<std::string, std::string>, DiffCell> diffs;     // (method, domain), method != vs
  std::string interval;  // how the intervals were drawn (interval_note), "" without
  // The best (lowest) method per domain; empty when no method has a value there.
  std::string best(const std::string& domain) const;
};

// Runs scored per environment (EvalOptions::by forced to env) or, with by = tag, per environment
// and tag (groups "ENV/TAG", tags_by_env), with the datasets they read (each dataset folder read
// once, keyed by the folder as given).
struct ScoredRuns {
  std::vector<RunSpec> runs;
  std::vector<std::vector<EvalReport>> seeds;  // per run, every seed's report (at least one)
  // Run i's first seed's report.
  const EvalReport& report(std::size_t i) const { return seeds.at(i).front(); }
  std::map<std::string, Dataset> datasets;
  EvalOptions opts;  // as scored (by = env, or tag)
  TagSummary tags;   // by = tag: the rows that named a frame of any of the datasets
};
ScoredRuns score_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts);

// The table of already scored runs; a (method, domain) pair given twice is a UsageError. The
// domains are the runs' groups (environments, or "ENV/TAG" when scored by tag: a column of a
// training environment is then a training domain too). With vs
// (a method of the runs, else a UsageError) the table also holds every other method's paired
// difference to it on the domains both scored.
CompareTable make_table(const ScoredRuns& scored, TableMetric metric, const std::set<std::string>& train_domains,
                        const std::string& vs = "");
CompareTable make_table(const ScoredRuns& scored, const std::string& metric, const std::set<std::string>& train_domains,
                        const std::string& vs = "");  // parse_table_metric

// Scores every run per environment and tabulates `metric` (score_runs + make_table).
CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts, TableMetric metric,
                          const std::set<std::string>& train_domains, const std::string& vs = "");
CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts, const std::string& metric,
                          const std::set<std::string>& train_domains, const std::string& vs = "");

// The per-frame values of a table metric in a sample (miss: 0 or 1).
double sample_value(const SampleResult& r, TableMetric metric);

// Escapes & < > " ' for HTML text and attribute values.
std::string html_escape(const std::string& s);

// The formats of dgeval compare.
enum class TableFormat { kText, kMd, kCsv, kJson, kLatex };
inline constexpr auto kTableFormats = make_enum_table<TableFormat>({{TableFormat::kText, "text"},
                                                                    {TableFormat::kMd, "md"},
                                                                    {TableFormat::kCsv, "csv"},
                                                                    {TableFormat::kJson, "json"},
                                                                    {TableFormat::kLatex, "latex"}});
std::string render_table(const CompareTable& t, TableFormat format);
// The report's <table class="compare" id="compare-METRIC"> element.
std::string render_table_html(const CompareTable& t);
// format: a kTableFormats name or html; OptionError "format = NAME: ..." otherwise.
std::string render_table(const CompareTable& t, const std::string& format);

}  // namespace dgkit::metrics
