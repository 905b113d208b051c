#pragma once
// The map options of every tool that reads a road map (dgraster crop and batch, dgalign map):
// the same flags with the same names, read through map::load_map, the same warnings printed.
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "dgkit/map/load.hpp"

namespace dgkit::tools {

struct MapArgs {
  std::string map;
  bool strict = false;         // --strict-map (--strict: dgraster's old spelling)
  bool file_frame = false;     // OpenDRIVE: the file's own x/y (dgraster crop --x/--y without a frame)
  std::string cache = "none";  // --map-cache: none, auto (next to the map) or a cache file
};

// --map (required), --strict-map and --map-cache on cmd.
void add_map_options(CLI::App* cmd, MapArgs& a);
// --strict-map (alias --strict) and --map-cache alone, for a tool with its own --map (dgsynth).
void add_map_read_options(CLI::App* cmd, bool& strict, std::string& cache);
// "TOOL: warning: ..." for a cache file not used (cache_note), then each of warnings.
void print_map_warnings(const std::string& tool, const std::vector<std::string>& warnings,
                        const std::string& cache_note);

// Reads the map into frame (only the ways that reach region, when given: MapOptions::region) and
// prints "TOOL: warning: ..." for what a cut extract lacks and for a cache file not used.
map::RoadGraph load_map(const std::string& tool, const MapArgs& a, const LocalFrame& frame,
                        std::optional<map::MapRegion> region = std::nullopt);

// The map options as a run's provenance records them: {"map", "strict_map", "map_cache"}.
nlohmann::json map_args_json(const MapArgs& a);

}  // namespace dgkit::tools
