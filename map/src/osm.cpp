// OSM reading with libosmium: node positions by id (positive and negative ids, as JOSM writes
// them: osm_nodes.hpp), a handler that turns drivable highway ways into graph ways, and counts
// of what a cut extract lacks. With osm_areas.cpp, the only translation units that include
// libosmium.
#include <osmium/handler.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/thread/pool.hpp>
#include <osmium/visitor.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <thread>
#if defined(__GLIBC__)
#include <malloc.h>  // malloc_trim
#endif
#include <unordered_map>

#include "dgkit/core/error.hpp"
#include "dgkit/map/graph.hpp"
#include "osm_errors.hpp"
#include "osm_nodes.hpp"
#include "osm_roads.hpp"

namespace dgkit::map {

namespace {

double parse_width(const char* s) {
  if (s == nullptr) return 0.0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || !(v > 0.5) || v > 100.0) return 0.0;  // unparsable or implausible: use default
  while (*end == ' ') ++end;
  if (*end == '\0' || std::strcmp(end, "m") == 0) return v;
  return 0.0;  // other units (ft, '): use the default
}

int parse_lanes(const char* s) {
  if (s == nullptr) return 0;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  return (end != s && v > 0 && v < 20) ? static_cast<int>(v) : 0;
}

class RoadHandler : public osmium::handler::Handler {
 public:
  RoadHandler(const std::string& file, const MapOptions& opts, const osmium::Box& bounds, OsmRoads& g)
      : file_(file), opts_(opts), bounds_(bounds), g_(g) {}

  void node(const osmium::Node& n) {
    if (!n.location().valid())  // e.g. lat="1e300", or no lat/lon: not a cut extract, a broken file
      throw DataError(
          file_, 0,
          "node " + std::to_string(n.id()) + ": expected lat/lon inside the WGS84 range (-90..90, -180..180)");
    ++g_.stats.nodes;
    if (g_.stats.has_bounds && !bounds_.contains(n.location())) ++g_.stats.nodes_outside_bounds;
    locations_.add(n.id(), n.location());
  }

  void way(const osmium::Way& w) {
    ++g_.stats.ways;
    way_ids_.push_back(w.id());
    const char* hw = w.tags()["highway"];
    if (hw == nullptr) return;
    ++g_.stats.highway_ways;
    RoadClass cls;
    if (!parse_road_class(hw, cls)) return;
    ++g_.stats.drivable_ways;
    Way proto;
    proto.osm_id = w.id();
    proto.cls = cls;
    proto.lanes = parse_lanes(w.tags()["lanes"]);
    proto.width_m = parse_width(w.tags()["width"]);
    if (proto.width_m == 0.0) proto.width_m = proto.lanes > 0 ? proto.lanes * kLaneWidth : default_width(cls);
    proto.direction = parse_direction(w.tags()["oneway"], w.tags()["junction"], cls);
    // Only the drivable ways look their nodes up: most ways of a map are not roads.
    if (!locations_.prepared()) locations_.prepare();

    // Split at missing nodes: each run of known nodes with >= 2 nodes becomes a way.
    std::vector<std::vector<std::uint32_t>> runs(1);
    bool missing = false;
    for (const auto& nr : w.nodes()) {
      const osmium::Location location = locations_.find(nr.ref());
      if (!location.valid()) {
        ++g_.stats.missing_node_refs;
        if (!missing && g_.stats.ways_with_missing_nodes == 0) {
          g_.stats.first_missing_way = w.id();
          g_.stats.first_missing_node = nr.ref();
        }
        if (opts_.strict)
          throw DataError(file_, 0,
                          "way " + std::to_string(w.id()) + " references node " + std::to_string(nr.ref()) +
                              ", which is not in the file (a cut extract; drop strict to keep "
                              "the known parts)");
        missing = true;
        if (!runs.back().empty()) runs.emplace_back();
        continue;
      }
      auto it = graph_index_.find(nr.ref());
      std::uint32_t idx;
      if (it == graph_index_.end()) {
        idx = g_.add_node(location.lat(), location.lon(), nr.ref());
        graph_index_.emplace(nr.ref(), idx);
      } else {
        idx = it->second;
      }
      if (runs.back().empty() || runs.back().back() != idx) runs.back().push_back(idx);
    }
    if (missing) ++g_.stats.ways_with_missing_nodes;
    int kept = 0;
    for (auto& r : runs) {
      if (r.size() < 2) continue;
      Way piece = proto;
      piece.nodes = std::move(r);
      g_.ways.push_back(std::move(piece));
      ++kept;
    }
    if (kept == 0) ++g_.stats.ways_dropped;
    if (kept > 1) g_.stats.ways_split += kept - 1;
  }

  void relation(const osmium::Relation& r) {
    ++g_.stats.relations;
    relation_ids_.push_back(r.id());
    for (const auto& m : r.members()) members_.emplace_back(m.type(), m.ref());
  }

  void finish() {
    g_.stats.relation_members = static_cast<std::int64_t>(members_.size());
    locations_.prepare();
    for (auto* ids : {&way_ids_, &relation_ids_})
      if (!std::is_sorted(ids->begin(), ids->end())) std::sort(ids->begin(), ids->end());
    for (const auto& [type, ref] : members_) {
      bool known = false;
      if (type == osmium::item_type::node)
        known = locations_.find(ref).valid();  // every node of the file has a valid location
      else if (type == osmium::item_type::way)
        known = std::binary_search(way_ids_.begin(), way_ids_.end(), ref);
      else
        known = std::binary_search(relation_ids_.begin(), relation_ids_.end(), ref);
      if (!known) ++g_.stats.relation_members_missing;
    }
  }

 private:
  const std::string& file_;
  const MapOptions& opts_;
  osmium::Box bounds_;
  OsmRoads& g_;
  std::unordered_map<std::int64_t, std::uint32_t> graph_index_;
  detail::NodeLocations locations_;  // every node of the file (also the nodes of relation members)
  // The way and relation ids of the file, for the relation members missing from it: sorted
  // vectors, 8 bytes an id (a hash set took ~6x the memory and a fifth of the time of reading a
  // large extract).
  std::vector<std::int64_t> way_ids_, relation_ids_;
  std::vector<std::pair<osmium::item_type, std::int64_t>> members_;
};

// Threads that inflate and decode PBF blocks: every core, at least two, at most eight.
int decode_threads() { return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 2u, 8u)); }

}  // namespace

std::uint32_t OsmRoads::add_node(double node_lat, double node_lon, std::int64_t id) {
  lat.push_back(node_lat);
  lon.push_back(node_lon);
  node_ids.push_back(id);
  return static_cast<std::uint32_t>(node_ids.size() - 1);
}

OsmRoads read_osm_roads(const std::filesystem::path& path, const MapOptions& opts) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) throw DataError(file, 0, "no such map file");
  OsmRoads g;
  detail::with_osm_errors(file, [&] {
    // PBF blocks are inflated and decoded on this pool while the handler runs here. libosmium's
    // default pool is the cores less two (one thread on two cores); no metadata (versions,
    // timestamps, users) is decoded: nothing here reads it.
    osmium::thread::Pool pool{decode_threads()};
    osmium::io::Reader reader{osmium::io::File{file}, pool, osmium::io::read_meta::no};
    const osmium::Box bounds = reader.header().box();
    g.stats.has_bounds = bounds.valid();
    RoadHandler roads{file, opts, bounds, g};
    osmium::apply(reader, roads);
    reader.close();
    roads.finish();
  });
  return g;
}

void release_freed_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

RoadGraph read_osm(const std::filesystem::path& path, const LocalFrame& frame, const MapOptions& opts) {
  RoadGraph g = project(read_osm_roads(path, opts), frame, opts.region);
  release_freed_memory();
  return g;
}

}  // namespace dgkit::map
