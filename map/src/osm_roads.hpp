#pragma once
// The drivable ways of an OSM file before projection (internal to dgkit::map): what
// read_osm reads (src/osm.cpp) and the map cache stores (src/map_cache.cpp), so that a cached
// map projects into any frame bit for bit as a fresh read does.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dgkit/map/graph.hpp"

namespace dgkit::map {

struct OsmRoads {
  std::vector<double> lat, lon;        // deg, WGS84, per graph node (the graph's numbering)
  std::vector<std::int64_t> node_ids;  // OSM ids
  std::vector<Way> ways;               // Way::nodes index the vectors above
  MapStats stats;
  std::uint32_t add_node(double node_lat, double node_lon, std::int64_t id);
};

OsmRoads read_osm_roads(const std::filesystem::path& file, const MapOptions& opts);
// The same through libosmium's reader whatever the format (the tests compare the two).
OsmRoads read_osm_roads_with_libosmium(const std::filesystem::path& file, const MapOptions& opts);
// The road graph in frame: nodes projected, ways added in order, finalized; with a region
// only the ways that reach it (MapOptions::region), their nodes in the same relative order.
RoadGraph project(const OsmRoads& roads, const LocalFrame& frame, const std::optional<MapRegion>& region = {});

// Gives the pages of freed memory back to the system (glibc keeps them otherwise). Called once a
// reader's whole-file temporaries are gone: the location index of every node (16 bytes a node),
// libosmium's buffers and the ways outside the region, so a process reading a country for a few
// crops holds what the crops need, not what the file held (bench_raster figure 5).
void release_freed_memory();

}  // namespace dgkit::map
