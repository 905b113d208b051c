#pragma once
// The road reader's handling of OSM objects (internal to src/osm*.cpp), whichever decoder
// produced them: libosmium's reader (XML, and PBF the fast decoder does not take) or the PBF
// decoder of osm_pbf.cpp. Objects arrive in file order as plain values: a node's id and
// location, a way's id, the five tags the road graph reads and its node ids, a relation's
// members. Drivable highway ways become graph ways; everything else is counted for MapStats.
#include <osmium/osm/box.hpp>
#include <osmium/osm/item_type.hpp>
#include <osmium/osm/location.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dgkit/map/graph.hpp"
#include "osm_nodes.hpp"
#include "osm_roads.hpp"

namespace dgkit::map::detail {

// The tags of a highway way the graph reads (nullptr: the way does not have it).
struct RoadTags {
  const char* highway = nullptr;
  const char* lanes = nullptr;
  const char* width = nullptr;
  const char* oneway = nullptr;
  const char* junction = nullptr;
};

using Member = std::pair<osmium::item_type, std::int64_t>;

class RoadHandler {
 public:
  RoadHandler(const std::string& file, const MapOptions& opts, OsmRoads& g) : file_(file), opts_(opts), g_(g) {}

  // The file header's bounding box (invalid: none); before the first node.
  void set_bounds(const osmium::Box& bounds);
  // Room for about n nodes, so that the location index grows without copies.
  void reserve_nodes(std::size_t n) { locations_.reserve(n); }

  void node(std::int64_t id, osmium::Location location);
  // Consecutive nodes of the file, as node() takes them one by one.
  void nodes(std::span<const std::pair<std::int64_t, osmium::Location>> run);
  // A way without a highway tag.
  void other_way(std::int64_t id);
  // A way with a highway tag (tags.highway set) and its node ids in order.
  void highway_way(std::int64_t id, const RoadTags& tags, std::span<const std::int64_t> refs);
  void relation(std::int64_t id, std::span<const Member> members);
  // After the last object: the relation members missing from the file.
  void finish();

 private:
  const std::string& file_;
  const MapOptions& opts_;
  osmium::Box bounds_;
  OsmRoads& g_;
  std::unordered_map<std::int64_t, std::uint32_t> graph_index_;
  NodeLocations locations_;  // every node of the file (also the nodes of relation members)
  // The way and relation ids of the file, and the relations' members by type, as sorted
  // vectors once the file is read: finish() counts the members the file lacks in one merge
  // of each pair, whatever the order of the file (8 bytes an id: a hash set took ~6x the
  // memory and a fifth of the time of reading a large extract).
  std::vector<std::int64_t> way_ids_, relation_ids_;
  std::vector<std::int64_t> node_members_, way_members_, relation_members_;
  std::vector<std::vector<std::uint32_t>> runs_;  // of the way being read (reused)
  Way road(std::int64_t id, RoadClass cls, const RoadTags& tags) const;
  void add_runs(const Way& proto);
};

// Threads that inflate and decode PBF blocks: every core, at least two, at most eight.
int decode_threads();

}  // namespace dgkit::map::detail
