#pragma once
// dgeval subcommands; each lives in command_<name>.cpp and is registered in main.cpp. The metric
// and diagnose options they share are bound here once (command_ade.cpp, command_diagnose.cpp).
#include <CLI/CLI.hpp>
#include <set>
#include <string>
#include <vector>

#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/ade_report.hpp"
#include "dgkit/metrics/compare.hpp"
#include "dgkit/metrics/diagnose.hpp"

namespace dgkit::tools::dgeval {

// The options that shape the metrics (ade, compare, plot horizon|domains, report).
struct MetricArgs {
  metrics::EvalOptions eval;           // turn_threshold_rad from turn_deg, tags from tag_files (eval_options)
  double turn_deg = 15.0;              // --turn-deg
  std::vector<std::string> tag_files;  // --tags (ade, compare, plot domains)
};

// --mask, --minade, --miss, --miss-threshold, --turn-deg, --bootstrap, --seed, --t-tolerance,
// --points, --horizon, --max-gap bound to a.
void add_eval_options(CLI::App* c, MetricArgs* a);
// --tags FILE (repeatable), the frames' tags of --by tag, bound to a.
void add_tags_option(CLI::App* c, MetricArgs* a);
// The options with the turn threshold in radians and the tag files read; OptionError (the flag
// named by run_app) for an invalid value, UsageError for --by tag without --tags or the reverse,
// DataError for a bad tags file.
metrics::EvalOptions eval_options(const MetricArgs& a);
// compare's and plot domains' --by env|tag (default env) and --tags, bound to a.
void add_table_by_options(CLI::App* c, MetricArgs* a);
// Scores the runs and tabulates metric (metrics::compare_runs), warning of tag rows that named no
// frame of any dataset (command_compare.cpp).
metrics::CompareTable score_table(const std::vector<metrics::RunSpec>& specs, const metrics::EvalOptions& eo,
                                  metrics::TableMetric metric, const std::set<std::string>& train,
                                  const std::string& vs);
// Prints "dgeval: warning: ..." to stderr when some tag rows named no frame (what: of what).
void warn_unmatched_tags(const metrics::TagSummary& s, const std::string& what);
// turn_deg in radians; OptionError "turn_deg = V: ..." unless a positive angle.
double turn_threshold_rad(double turn_deg);

// What `dgeval ade` and its alias `dgeval --ade` take.
struct AdeArgs {
  std::string dataset;
  std::string pred;
  metrics::Baseline baseline = metrics::Baseline::kCv;
  CLI::Option* baseline_flag = nullptr;   // --baseline (given: count() > 0)
  double accel_window_s = kAccelWindowS;  // --accel-window: the ca baseline's past window
  metrics::AdeFormat format = metrics::AdeFormat::kTable;
  std::string output;
  MetricArgs metric;  // and --by into metric.eval.by
};
// --dataset, --pred, --baseline, --accel-window, --by, the metric options, --format, -o.
void add_ade_options(CLI::App* c, AdeArgs* a);
// Scores and prints; `mode` ("--ade" or "ade") names the command in usage errors.
void run_ade(const AdeArgs& a, const std::string& mode);
// The ca window's check: OptionError "accel_window_s = V: rule".
void check_accel_window(double accel_window_s);

// --image-every, --routemaps, --speed-bin, --curvature-bin, --min-path, --turn-deg, --points,
// --horizon, --max-gap (diagnose, plot diagnostics).
void add_diagnose_options(CLI::App* c, metrics::DiagnoseOptions* o, double* turn_deg);
// Only --image-every, --routemaps, --speed-bin, --curvature-bin, --min-path (report: the
// future and turn threshold come from the metric options).
void add_diagnose_sampling_options(CLI::App* c, metrics::DiagnoseOptions* o);
// Reads each dataset folder for the metrics (metrics_read_options).
std::vector<Dataset> read_datasets(const std::vector<std::string>& folders);

void add_ade(CLI::App& app);       // command_ade.cpp
void add_compare(CLI::App& app);   // command_compare.cpp
void add_predict(CLI::App& app);   // command_predict.cpp
void add_plot(CLI::App& app);      // command_plot.cpp
void add_report(CLI::App& app);    // command_report.cpp
void add_diagnose(CLI::App& app);  // command_diagnose.cpp
void add_view(CLI::App& app);      // command_view.cpp

}  // namespace dgkit::tools::dgeval
