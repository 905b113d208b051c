// dgconvert: raw driving logs to the dgkit dataset format (docs/dgconvert.md).
#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dgconvert: normalise raw driving logs into the dgkit dataset format", "dgconvert"};
  app.set_version_flag("--version", dgkit::kVersion);
  app.require_subcommand(1);
  dgkit::tools::dgconvert::add_kitti(app);
  dgkit::tools::dgconvert::add_robotcar(app);
  dgkit::tools::dgconvert::add_carla(app);
  dgkit::tools::dgconvert::add_comma2k19(app);
  dgkit::tools::dgconvert::add_bench2drive(app);
  dgkit::tools::dgconvert::add_nuscenes(app);
  dgkit::tools::dgconvert::add_validate(app);
  dgkit::tools::dgconvert::add_info(app);
  return dgkit::tools::run_app(app, argc, argv);
}
