#pragma once
// dgconvert subcommands; each lives in command_<name>.cpp and is registered in main.cpp.
namespace CLI {
class App;
}

namespace dgkit::tools::dgconvert {

void add_kitti(CLI::App& app);
void add_robotcar(CLI::App& app);
void add_carla(CLI::App& app);
void add_comma2k19(CLI::App& app);
void add_bench2drive(CLI::App& app);
void add_nuscenes(CLI::App& app);
void add_validate(CLI::App& app);
void add_info(CLI::App& app);

}  // namespace dgkit::tools::dgconvert
