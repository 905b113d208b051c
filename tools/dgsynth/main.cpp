// dgsynth: synthetic raw driving logs (KITTI raw, Oxford RobotCar, CARLA) rendered from an
// OpenStreetMap world, with the true trajectory beside them (docs/dgsynth.md).
#include "../common/cli.hpp"
#include "command_generate.hpp"
#include "dgkit/core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "dgsynth: generate a raw driving log (KITTI raw drive, RobotCar run or CARLA log) from an OSM map, "
      "with its ground-truth trajectory",
      "dgsynth"};
  app.set_version_flag("--version", dgkit::kVersion);
  dgkit::tools::dgsynth::Args args;
  dgkit::tools::dgsynth::add_generate(app, args);
  app.callback([&args] { dgkit::tools::dgsynth::run_generate(args); });
  return dgkit::tools::run_app(app, argc, argv);
}
