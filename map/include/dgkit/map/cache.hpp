#pragma once
// A file cache of parsed OpenStreetMap road graphs, so that a large extract is parsed once:
// the drivable ways with their nodes' latitude and longitude as read (any frame then projects
// them bit for bit as a fresh read does) and the read's counts. Keyed by the map's SHA-256 and
// the options that change the graph (MapOptions::strict); a cache file that does not match,
// is truncated or corrupt is ignored and rewritten (temporary file + rename). OpenDRIVE maps
// are read as usual (not cached).
#include <filesystem>
#include <string>

#include "dgkit/map/graph.hpp"

namespace dgkit::map {

// The default cache file of a map: next to it, "<map file name>.dgkit-graph".
std::filesystem::path default_map_cache(const std::filesystem::path& map);

struct MapCacheReport {
  bool hit = false;      // the graph came from the cache file
  bool written = false;  // the cache file was (re)written
  std::string note;      // why the file was not used or not written (empty when all went well)
};

// read_map through cache_file. Reading errors are read_map's; a cache file that cannot be
// read or written is never an error (report.note says why).
RoadGraph read_map_cached(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts,
                          const std::filesystem::path& cache_file, MapCacheReport& report);

}  // namespace dgkit::map
