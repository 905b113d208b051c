// RoadHandler (osm_handler.hpp): drivable highway ways into graph ways, split at nodes the file
// lacks, and the counts of what a cut extract lacks.
#include "osm_handler.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "dgkit/core/error.hpp"
#include "dgkit/core/runtime.hpp"

namespace dgkit::map::detail {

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

}  // namespace

int decode_threads() { return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 2u, 8u)); }

void RoadHandler::set_bounds(const osmium::Box& bounds) {
  bounds_ = bounds;
  g_.stats.has_bounds = bounds.valid();
}

namespace {

[[noreturn]] void invalid_node(const std::string& file, std::int64_t id) {
  // e.g. lat="1e300", or no lat/lon: not a cut extract, a broken file
  throw DataError(file, 0,
                  "node " + std::to_string(id) + ": expected lat/lon inside the WGS84 range (-90..90, -180..180)");
}

}  // namespace

void RoadHandler::node(std::int64_t id, osmium::Location location) {
  const std::pair<std::int64_t, osmium::Location> one{id, location};
  nodes({&one, 1});
}

void RoadHandler::nodes(std::span<const std::pair<std::int64_t, osmium::Location>> run) {
  std::int64_t outside = 0;
  for (const auto& [id, location] : run) {
    if (!location.valid()) invalid_node(file_, id);  // the read ends: no count matters
    outside += g_.stats.has_bounds && !bounds_.contains(location);
  }
  g_.stats.nodes += static_cast<std::int64_t>(run.size());
  g_.stats.nodes_outside_bounds += outside;
  locations_.add(run);
}

void RoadHandler::other_way(std::int64_t id) {
  ++g_.stats.ways;
  grow_large(way_ids_, 1);
  way_ids_.push_back(id);
}

Way RoadHandler::road(std::int64_t id, RoadClass cls, const RoadTags& tags) const {
  Way proto;
  proto.osm_id = id;
  proto.cls = cls;
  proto.lanes = parse_lanes(tags.lanes);
  proto.width_m = parse_width(tags.width);
  if (proto.width_m == 0.0) proto.width_m = proto.lanes > 0 ? proto.lanes * kLaneWidth : default_width(cls);
  proto.direction = parse_direction(tags.oneway, tags.junction, cls);
  return proto;
}

void RoadHandler::highway_way(std::int64_t id, const RoadTags& tags, std::span<const std::int64_t> refs) {
  other_way(id);
  ++g_.stats.highway_ways;
  RoadClass cls;
  if (!parse_road_class(tags.highway, cls)) return;
  ++g_.stats.drivable_ways;
  const Way proto = road(id, cls, tags);
  // Only the drivable ways look their nodes up: most ways of a map are not roads.
  if (!locations_.prepared()) locations_.prepare();

  // Split at missing nodes: each run of known nodes with >= 2 nodes becomes a way.
  runs_.assign(1, {});
  bool missing = false;
  for (const std::int64_t ref : refs) {
    const osmium::Location location = locations_.find(ref);
    if (!location.valid()) {
      ++g_.stats.missing_node_refs;
      if (!missing && g_.stats.ways_with_missing_nodes == 0) {
        g_.stats.first_missing_way = id;
        g_.stats.first_missing_node = ref;
      }
      if (opts_.strict)
        throw DataError(file_, 0,
                        "way " + std::to_string(id) + " references node " + std::to_string(ref) +
                            ", which is not in the file (a cut extract; drop strict to keep "
                            "the known parts)");
      missing = true;
      if (!runs_.back().empty()) runs_.emplace_back();
      continue;
    }
    auto it = graph_index_.find(ref);
    std::uint32_t idx;
    if (it == graph_index_.end()) {
      idx = g_.add_node(location.lat(), location.lon(), ref);
      graph_index_.emplace(ref, idx);
    } else {
      idx = it->second;
    }
    if (runs_.back().empty() || runs_.back().back() != idx) runs_.back().push_back(idx);
  }
  if (missing) ++g_.stats.ways_with_missing_nodes;
  add_runs(proto);
}

void RoadHandler::add_runs(const Way& proto) {
  int kept = 0;
  for (auto& r : runs_) {
    if (r.size() < 2) continue;
    Way piece = proto;
    piece.nodes = std::move(r);
    g_.ways.push_back(std::move(piece));
    ++kept;
  }
  if (kept == 0) ++g_.stats.ways_dropped;
  if (kept > 1) g_.stats.ways_split += kept - 1;
}

void RoadHandler::relation(std::int64_t id, std::span<const Member> members) {
  ++g_.stats.relations;
  grow_large(relation_ids_, 1);
  relation_ids_.push_back(id);
  g_.stats.relation_members += static_cast<std::int64_t>(members.size());
  for (const auto& [type, ref] : members) {
    auto& to = type == osmium::item_type::node  ? node_members_
               : type == osmium::item_type::way ? way_members_
                                                : relation_members_;
    grow_large(to, 1);
    to.push_back(ref);
  }
}

namespace {

void sort_if_needed(std::vector<std::int64_t>& v) {
  if (!std::is_sorted(v.begin(), v.end())) std::sort(v.begin(), v.end());
}

// How many entries of members (sorted, repeats counted) ids (sorted) lacks.
template <class Ids, class Key>
std::int64_t count_missing(const std::vector<std::int64_t>& members, const Ids& ids, Key key) {
  std::int64_t missing = 0;
  auto it = ids.begin();
  for (const std::int64_t m : members) {
    while (it != ids.end() && key(*it) < m) ++it;
    if (it == ids.end() || key(*it) != m) ++missing;
  }
  return missing;
}

}  // namespace

void RoadHandler::finish() {
  locations_.prepare();
  for (auto* v : {&way_ids_, &relation_ids_, &node_members_, &way_members_, &relation_members_}) sort_if_needed(*v);
  const auto same = [](std::int64_t id) { return id; };
  g_.stats.relation_members_missing +=
      count_missing(node_members_, locations_.entries(), [](const auto& e) { return e.first; }) +
      count_missing(way_members_, way_ids_, same) + count_missing(relation_members_, relation_ids_, same);
}

}  // namespace dgkit::map::detail
