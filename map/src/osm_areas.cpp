// Buildings and land use with libosmium's multipolygon manager and area assembler (closed ways
// and type=multipolygon relations), the second half of the OSM reader module (src/osm.cpp
// reads the roads the same way: one location index for positive and negative ids, the same
// DataError for every libosmium failure).
#include <osmium/area/assembler.hpp>
#include <osmium/area/multipolygon_manager.hpp>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/sparse_mem_array.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/relations/relations_manager.hpp>
#include <osmium/tags/tags_filter.hpp>
#include <osmium/visitor.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <string_view>

#include "dgkit/core/error.hpp"
#include "dgkit/map/areas.hpp"
#include "osm_errors.hpp"

namespace dgkit::map {

namespace {

using Index = osmium::index::map::SparseMemArray<osmium::unsigned_object_id_type, osmium::Location>;
using LocationHandler = osmium::handler::NodeLocationsForWays<Index, Index>;

bool one_of(const char* v, std::initializer_list<std::string_view> values) {
  if (v == nullptr) return false;
  for (auto s : values)
    if (s == v) return true;
  return false;
}

// The kind of an area from its tags; false when it is none we draw.
bool area_kind(const osmium::TagList& t, AreaKind& out) {
  const char* b = t["building"];
  if (b != nullptr && std::strcmp(b, "no") != 0) {
    out = AreaKind::kBuilding;
    return true;
  }
  const char* landuse = t["landuse"];
  const char* leisure = t["leisure"];
  const char* natural = t["natural"];
  const char* amenity = t["amenity"];
  if (one_of(natural, {"water"}) || one_of(t["waterway"], {"riverbank"}) || one_of(landuse, {"reservoir", "basin"})) {
    out = AreaKind::kWater;
  } else if (one_of(landuse, {"forest"}) || one_of(natural, {"wood"})) {
    out = AreaKind::kForest;
  } else if (one_of(landuse, {"grass", "meadow", "recreation_ground", "village_green", "cemetery", "allotments",
                              "farmland", "orchard", "greenfield"}) ||
             one_of(leisure, {"park", "garden", "pitch", "common", "golf_course", "playground"}) ||
             one_of(natural, {"grassland", "scrub", "heath"})) {
    out = AreaKind::kGrass;
  } else if (one_of(landuse, {"residential", "commercial", "retail", "industrial", "railway", "construction",
                              "education", "garages", "religious"}) ||
             one_of(amenity, {"parking", "university", "school", "college"})) {
    out = AreaKind::kPaved;
  } else {
    return false;
  }
  return true;
}

osmium::TagsFilter make_filter() {
  osmium::TagsFilter f{false};
  for (const char* key : {"building", "landuse", "leisure", "natural", "amenity", "waterway"})
    f.add_rule(true, osmium::TagMatcher{key});
  return f;
}

class AreaHandler : public osmium::handler::Handler {
 public:
  AreaHandler(const LocalFrame& frame, Areas& out) : frame_(frame), out_(out) {}

  void area(const osmium::Area& a) {
    AreaKind kind;
    if (!area_kind(a.tags(), kind)) return;
    for (const auto& outer : a.outer_rings()) {
      Area area;
      area.osm_id = a.orig_id();
      area.from_relation = !a.from_way();
      area.kind = kind;
      area.outer = ring(outer);
      if (area.outer.size() < 3) continue;
      orient(area.outer, true);
      for (const auto& inner : a.inner_rings(outer)) {
        auto h = ring(inner);
        if (h.size() < 3) continue;
        orient(h, false);
        area.holes.push_back(std::move(h));
      }
      if (kind == AreaKind::kBuilding) {
        area.height_m = parse_length_m(a.tags()["height"]);
        area.min_height_m = parse_length_m(a.tags()["min_height"]);
        const char* lv = a.tags()["building:levels"];
        if (lv != nullptr) {
          char* end = nullptr;
          const double v = std::strtod(lv, &end);
          if (end != lv && v > 0 && v < 200) area.levels = v;
        }
        out_.buildings.push_back(std::move(area));
        ++out_.stats.buildings;
      } else {
        out_.land.push_back(std::move(area));
        ++out_.stats.land;
      }
    }
  }

 private:
  template <typename Ring>
  std::vector<Vec2> ring(const Ring& r) const {
    std::vector<Vec2> pts;
    for (const auto& nr : r) {
      if (!nr.location().valid()) return {};
      const Eigen::Vector3d p = frame_.forward({nr.location().lat(), nr.location().lon(), frame_.origin().alt});
      if (pts.empty() || pts.back().x != p.x() || pts.back().y != p.y()) pts.push_back({p.x(), p.y()});
    }
    if (pts.size() > 1 && pts.front().x == pts.back().x && pts.front().y == pts.back().y) pts.pop_back();
    return pts;
  }

  static void orient(std::vector<Vec2>& r, bool ccw) {
    double a2 = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const Vec2& p = r[i];
      const Vec2& q = r[(i + 1) % r.size()];
      a2 += p.x * q.y - q.x * p.y;
    }
    if ((a2 > 0) != ccw) std::reverse(r.begin(), r.end());
  }

  const LocalFrame& frame_;
  Areas& out_;
};

}  // namespace

double parse_length_m(const char* s) {
  if (s == nullptr) return 0.0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || !(v > 0.0) || !(v < 1000.0)) return 0.0;
  while (*end == ' ') ++end;
  if (*end == '\0' || std::strcmp(end, "m") == 0) return v;
  return 0.0;
}

Areas read_osm_areas(const std::filesystem::path& path, const LocalFrame& frame) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) throw DataError(file, 0, "no such map file");
  Areas out;
  detail::with_osm_errors(file, [&] {
    const osmium::io::File input{file};
    osmium::area::Assembler::config_type config;
    osmium::area::MultipolygonManager<osmium::area::Assembler> manager{config, make_filter()};
    osmium::relations::read_relations(input, manager);  // pass 1: multipolygon relations

    Index pos, neg;
    LocationHandler locations{pos, neg};
    locations.ignore_errors();  // a cut extract: rings with missing nodes are dropped
    AreaHandler handler{frame, out};
    osmium::io::Reader reader{input, osmium::io::read_meta::no};
    osmium::apply(reader, locations,
                  manager.handler([&handler](osmium::memory::Buffer&& buffer) { osmium::apply(buffer, handler); }));
    reader.close();
    manager.for_each_incomplete_relation(
        [&](const osmium::relations::RelationHandle&) { ++out.stats.relations_incomplete; });
    const auto& st = manager.stats();
    out.stats.assembler_problems = static_cast<std::int64_t>(
        st.open_rings + st.duplicate_nodes + st.duplicate_segments + st.intersections + st.inner_with_same_tags +
        st.wrong_role + st.ways_in_multiple_rings + st.invalid_locations + st.overlapping_segments);
  });
  return out;
}

}  // namespace dgkit::map
