// dgalign: align trajectories (docs/dgalign.md).
//   dgalign traj --ref A --est B [--dof se3|sim3|yaw|origin] [--format text|json]
//   dgalign map --dataset DIR --map M.osm [--mode 2d|3d] [--window-m N] [--name icp] [--dry-run]
#include <iostream>
#include <string>
#include <string_view>

#include "../common/cli.hpp"
#ifdef DGKIT_HAVE_ALIGN_MAP
#include "command_map.hpp"
#endif
#include "command_traj.hpp"
#include "dgkit/core/runtime.hpp"
#include "dgkit/core/version.hpp"

int main(int argc, char** argv) {
  dgkit::keep_freed_memory();  // Umeyama and ICP on 100 k-pose arrays: no page faults per buffer
  CLI::App app{"dgalign: align trajectories to each other (APE/RPE after Umeyama alignment) or onto the road map (ICP)",
               "dgalign"};
  app.set_version_flag("--version", dgkit::kVersion);
  dgkit::tools::dgalign::add_traj(app);
#ifdef DGKIT_HAVE_ALIGN_MAP  // dgkit::align_map: PCL, on dgkit::map
  dgkit::tools::dgalign::add_map(app);
#else
  const char* no_map =
      "this dgalign is built without 'dgalign map' (ICP onto the roads needs PCL: "
      "configure dgkit with DGKIT_WITH_PCL ON)";
  app.footer(std::string("Note: ") + no_map + ".");
  if (argc > 1 && std::string_view(argv[1]) == "map") {
    std::cerr << "dgalign: error: " << no_map << "\n";
    return 2;  // bad arguments
  }
#endif
  app.require_subcommand(1);
  return dgkit::tools::run_app(app, argc, argv);
}
