// dgconvert carla LOG... -o OUT (placeholder until the reader lands)
#include "../common/cli.hpp"
#include "commands.hpp"
namespace dgkit::tools::dgconvert {
void add_carla(CLI::App&) {}
}  // namespace dgkit::tools::dgconvert
