#pragma once
// The drivable ways of an OSM file before projection (internal to dgkit::rasterize): what
// read_osm reads (src/osm.cpp) and the map cache stores (src/map_cache.cpp), so that a cached
// map projects into any frame bit for bit as a fresh read does.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dgkit/rasterize/map.hpp"

namespace dgkit::rasterize {

struct OsmRoads {
  std::vector<double> lat, lon;        // deg, WGS84, per graph node (the graph's numbering)
  std::vector<std::int64_t> node_ids;  // OSM ids
  std::vector<Way> ways;               // Way::nodes index the vectors above
  MapStats stats;
  std::uint32_t add_node(double node_lat, double node_lon, std::int64_t id);
};

OsmRoads read_osm_roads(const std::filesystem::path& file, const MapOptions& opts);
// The road graph in frame: nodes projected, ways added in order, finalized; with a region
// only the ways that reach it (MapOptions::region), their nodes in the same relative order.
RoadGraph project(const OsmRoads& roads, const LocalFrame& frame, const std::optional<MapRegion>& region = {});

}  // namespace dgkit::rasterize
