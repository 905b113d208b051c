#pragma once
// `dgalign traj`: align an estimated trajectory onto a reference, report APE and RPE.
#include <CLI/CLI.hpp>
#include <string>

#include "../common/cli.hpp"

#include "dgkit/align/traj.hpp"

namespace dgkit::tools::dgalign {

// Registers the subcommand; setup (the CLI11 option binding) only, work in run_traj.
void add_traj(CLI::App& app);

struct TrajArgs {
  align::SourceSpec ref, est;
  align::TrajOptions opts;
  Format format = Format::kText;  // text or json
  std::string output;             // report file; empty: stdout
  std::string plot;               // PNG of both trajectories and the APE along the path; empty: none
};
// Text or JSON report of a finished evaluation (exposed for tests).
std::string render_traj(const TrajArgs& a, const align::TrajReport& r);

}  // namespace dgkit::tools::dgalign
