#include "map_cli.hpp"

#include <iostream>

namespace dgkit::tools {

void add_map_options(CLI::App* cmd, MapArgs& a) {
  cmd->add_option("--map", a.map, "road map: OpenStreetMap (.osm, .osm.bz2, .osm.gz, .pbf) or OpenDRIVE (.xodr)")
      ->required();
  add_map_read_options(cmd, a.strict, a.cache);
}

void add_map_read_options(CLI::App* cmd, bool& strict, std::string& cache) {
  cmd->add_flag("--strict-map,--strict", strict,
                "a drivable way referencing a node not in the map file is an error (--strict: the old spelling)");
  add_field(cmd, "--map-cache", cache, "map_cache",
            "parsed road graph cache (OSM maps): none, auto (MAP.dgkit-graph next to the map) or a file; "
            "keyed by the map's SHA-256 and --strict-map, rewritten when it does not match")
      ->capture_default_str();
}

void print_map_warnings(const std::string& tool, const std::vector<std::string>& warnings,
                        const std::string& cache_note) {
  if (!cache_note.empty()) std::cerr << tool << ": warning: --map-cache: " << cache_note << "\n";
  for (const std::string& w : warnings) std::cerr << tool << ": warning: " << w << "\n";
}

map::RoadGraph load_map(const std::string& tool, const MapArgs& a, const LocalFrame& frame,
                        std::optional<map::MapRegion> region) {
  map::MapLoad how;
  how.map = a.map;
  how.options.strict = a.strict;
  how.options.file_frame = a.file_frame;
  how.options.region = region;
  how.cache = a.cache;
  map::LoadedMap m = map::load_map(how, frame);
  print_map_warnings(tool, m.warnings, m.cache_note);
  return std::move(m.graph);
}

nlohmann::json map_args_json(const MapArgs& a) {
  return {{"map", a.map}, {"strict_map", a.strict}, {"map_cache", a.cache}};
}

}  // namespace dgkit::tools
