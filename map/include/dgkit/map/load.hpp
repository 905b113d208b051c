#pragma once
// Reading a map as every front end reads one (dgraster, dgalign, the Python module): the reader
// chosen by the file name, the graph cache chosen by one spelling, and the warnings a user of a
// cut extract should hear, worded once.
#include <filesystem>
#include <string>
#include <vector>

#include "dgkit/map/cache.hpp"
#include "dgkit/map/graph.hpp"

namespace dgkit::map {

struct MapLoad {
  std::filesystem::path map;
  MapOptions options;
  // The parsed-graph cache: "none", "auto" (default_map_cache, next to the map) or a cache file.
  std::string cache = "none";
};

struct LoadedMap {
  RoadGraph graph;
  // One sentence each, naming the map ("map 'FILE': ..."): see warnings().
  std::vector<std::string> warnings;
  // Why the cache file was not used or not written (empty when all went well, or no cache).
  std::string cache_note;
};

// Reads how.map into frame. Throws UsageError for an empty cache name, DataError as read_map.
LoadedMap load_map(const MapLoad& how, const LocalFrame& frame);

// What a read found that the user should hear, without the map's name: drivable ways that
// reference nodes not in the file (kept in part), OpenDRIVE links to roads not in the file, and a
// map without a drivable road. Empty for a complete map.
std::vector<std::string> warnings(const MapStats& s);

}  // namespace dgkit::map
