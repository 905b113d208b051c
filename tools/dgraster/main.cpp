// dgraster: route-planning map crops from OpenStreetMap road graphs (docs/dgraster.md).
#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dgraster: ego-centred route-map crops from OpenStreetMap, one or a whole dataset", "dgraster"};
  app.set_version_flag("--version", dgkit::kVersion);
  app.require_subcommand(1);
  dgkit::tools::dgraster::add_crop(app);
  dgkit::tools::dgraster::add_batch(app);
  dgkit::tools::dgraster::add_merge(app);
  dgkit::tools::dgraster::add_synth_drive(app);
  return dgkit::tools::run_app(app, argc, argv);
}
