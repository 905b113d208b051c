// dgalign: align trajectories (docs/dgalign.md).
//   dgalign traj --ref A --est B [--dof se3|sim3|yaw|origin] [--format text|json]
// The map half (`dgalign map`, ICP onto OSM roads) is not implemented yet.
#include "../common/cli.hpp"
#include "command_traj.hpp"
#include "dgkit/core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dgalign: align trajectories to each other (APE/RPE after Umeyama alignment)", "dgalign"};
  app.set_version_flag("--version", dgkit::kVersion);
  dgkit::tools::dgalign::add_traj(app);
  app.require_subcommand(1);
  return dgkit::tools::run_app(app, argc, argv);
}
