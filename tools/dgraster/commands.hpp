#pragma once
// dgraster subcommands; each lives in command_<name>.cpp and is registered in main.cpp.
namespace CLI {
class App;
}

namespace dgkit::tools::dgraster {

void add_crop(CLI::App& app);
void add_batch(CLI::App& app);
void add_merge(CLI::App& app);
void add_synth_drive(CLI::App& app);

}  // namespace dgkit::tools::dgraster
