#pragma once
// What the dgeval subcommands share: the metric options and their checks (main.cpp).
#include <CLI/CLI.hpp>
#include <string>

#include "dgkit/metrics/ade.hpp"
#include "dgkit/metrics/diagnose.hpp"

namespace dgkit::tools::dgeval {

struct Args {
  bool ade = false;
  std::string dataset;
  std::string pred;
  std::string baseline;
  double accel_window_s = kAccelWindowS;  // --accel-window: the ca baseline's past window
  std::string by = "none";
  std::string mask = "valid";
  std::string minade = "argoverse";
  std::string miss = "fde";
  double turn_deg = 15.0;
  std::string format = "table";
  std::string output;
  metrics::EvalOptions eval;
};

// --mask, --minade, --miss, --miss-threshold, --turn-deg, --bootstrap, --seed, --t-tolerance,
// --points, --horizon, --max-gap bound to a.
void add_eval_options(CLI::App* c, Args* a);
// Throws UsageError naming the flag of an invalid value.
void check_common(const Args& a);
metrics::EvalOptions to_eval_options(const Args& a);

// --image-every, --routemaps, --speed-bin, --curvature-bin, --min-path, --turn-deg, --points,
// --horizon, --max-gap (diagnose, report).
void add_diagnose_options(CLI::App* c, metrics::DiagnoseOptions* o, double* turn_deg);
// Only --image-every, --routemaps, --speed-bin, --curvature-bin, --min-path (report: the
// future and turn threshold come from the metric options).
void add_diagnose_sampling_options(CLI::App* c, metrics::DiagnoseOptions* o);

void add_plot(CLI::App& app);      // command_plot.cpp
void add_report(CLI::App& app);    // command_report.cpp
void add_diagnose(CLI::App& app);  // command_diagnose.cpp

}  // namespace dgkit::tools::dgeval
