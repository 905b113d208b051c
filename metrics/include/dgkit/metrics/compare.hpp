#pragma once
// Cross-domain comparison tables (the paper's Table I shape): rows are methods, columns are
// the test domains (environment labels), the training domain marked, the best per column
// marked. Rendered as text, Markdown, CSV, JSON and LaTeX (booktabs).
#include <map>
#include <set>
#include <string>
#include <vector>

#include "dgkit/metrics/ade.hpp"

namespace dgkit::metrics {

// One scored run: predictions of a method on a dataset.
struct RunSpec {
  std::string method;
  std::string dataset;      // dataset folder
  std::string predictions;  // predictions CSV
};

// Parses "METHOD,DATASET,PREDICTIONS.csv"; throws UsageError naming the spec.
RunSpec parse_run_spec(const std::string& spec);

// The metrics a table can show (lower is better for all).
bool is_table_metric(const std::string& metric);
double metric_value(const Metrics& m, const std::string& metric);
Interval metric_ci(const Metrics& m, const std::string& metric);

struct CompareCell {
  double value = Metrics::kNaN;
  Interval ci;
  std::int64_t scored = 0;
};

struct CompareTable {
  std::string metric;                   // e.g. "ade"
  std::vector<std::string> methods;     // in order of first appearance
  std::vector<std::string> domains;     // sorted environment labels
  std::set<std::string> train_domains;  // marked columns
  std::map<std::pair<std::string, std::string>, CompareCell> cells;  // (method, domain)
  // The best (lowest) method per domain; empty when no method has a value there.
  std::string best(const std::string& domain) const;
};

// Runs scored per environment (EvalOptions::by forced to env), with the datasets they read
// (each dataset folder read once, keyed by the folder as given).
struct ScoredRuns {
  std::vector<RunSpec> runs;
  std::vector<EvalReport> reports;  // one per run
  std::map<std::string, Dataset> datasets;
};
ScoredRuns score_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts);

// The table of already scored runs; a (method, domain) pair given twice is a UsageError.
CompareTable make_table(const ScoredRuns& scored, const std::string& metric,
                        const std::set<std::string>& train_domains);

// Scores every run per environment and tabulates `metric` (score_runs + make_table).
CompareTable compare_runs(const std::vector<RunSpec>& runs, const EvalOptions& opts,
                          const std::string& metric, const std::set<std::string>& train_domains);

// Escapes & < > " ' for HTML text and attribute values.
std::string html_escape(const std::string& s);

// format: text | md | csv | json | latex | html (a <table id="compare-METRIC"> element)
std::string render_table(const CompareTable& t, const std::string& format);

}  // namespace dgkit::metrics
