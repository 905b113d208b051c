// The road graph of an OSM file's drivable ways in a frame (osm_roads.hpp): every way, or only
// those that reach a region of the frame (MapOptions::region), so that a country-sized map
// costs what the region needs.
#include <algorithm>
#include <cmath>
#include <limits>

#include "osm_roads.hpp"

namespace dgkit::map {

namespace {

constexpr std::uint32_t kUnset = std::numeric_limits<std::uint32_t>::max();

struct GeoBox {
  double min_lat, min_lon, max_lat, max_lon;
};

// A latitude/longitude box holding every point of the frame's box: the box's outline sampled
// every ~1/16 of a side, reversed, padded by 1 km and 5 % of its span (the frames are conformal
// or tangent-plane: over a region's extent its outline curves by far less than that).
GeoBox geo_bounds(const MapRegion& r, const LocalFrame& frame) {
  GeoBox g{90.0, 180.0, -90.0, -180.0};
  constexpr int kSteps = 16;
  for (int i = 0; i <= kSteps; ++i) {
    const double f = double(i) / kSteps;
    const double x = r.min_x + f * (r.max_x - r.min_x), y = r.min_y + f * (r.max_y - r.min_y);
    for (const auto& [px, py] : {std::pair{x, r.min_y}, {x, r.max_y}, {r.min_x, y}, {r.max_x, y}}) {
      const GeoPoint p = frame.reverse({px, py, 0.0});
      g.min_lat = std::min(g.min_lat, p.lat), g.max_lat = std::max(g.max_lat, p.lat);
      g.min_lon = std::min(g.min_lon, p.lon), g.max_lon = std::max(g.max_lon, p.lon);
    }
  }
  const double mid_lat = 0.5 * (g.min_lat + g.max_lat) * M_PI / 180.0;
  const double pad_lat = 1000.0 / 111000.0 + 0.05 * (g.max_lat - g.min_lat);
  const double pad_lon = 1000.0 / (111000.0 * std::max(0.01, std::cos(mid_lat))) + 0.05 * (g.max_lon - g.min_lon);
  return {g.min_lat - pad_lat, g.min_lon - pad_lon, g.max_lat + pad_lat, g.max_lon + pad_lon};
}

// A way meets the region when one of its segments' bounding boxes does (a way with no node in
// the region may still cross it). Nodes are projected once, on first use, into xy.
bool meets(const OsmRoads& r, const Way& w, const MapRegion& box, const GeoBox& geo, const LocalFrame& frame,
           std::vector<Vec2>& xy, std::vector<char>& done) {
  if (w.nodes.empty()) return false;
  double a0 = 1e300, a1 = -1e300, o0 = 1e300, o1 = -1e300;  // the way's lat/lon box
  for (const auto n : w.nodes) {
    a0 = std::min(a0, r.lat[n]), a1 = std::max(a1, r.lat[n]);
    o0 = std::min(o0, r.lon[n]), o1 = std::max(o1, r.lon[n]);
  }
  if (a1 < geo.min_lat || a0 > geo.max_lat || o1 < geo.min_lon || o0 > geo.max_lon) return false;
  const auto at = [&](std::uint32_t n) {
    if (!done[n]) {
      const Eigen::Vector3d p = frame.forward({r.lat[n], r.lon[n], frame.origin().alt});
      xy[n] = {p.x(), p.y()};
      done[n] = 1;
    }
    return xy[n];
  };
  Vec2 p = at(w.nodes[0]);
  for (std::size_t i = 0; i < w.nodes.size(); ++i) {
    const Vec2 q = at(w.nodes[i]);  // segment p-q (the first node alone when i == 0)
    if (std::max(p.x, q.x) >= box.min_x && std::min(p.x, q.x) <= box.max_x && std::max(p.y, q.y) >= box.min_y &&
        std::min(p.y, q.y) <= box.max_y)
      return true;
    p = q;
  }
  return false;
}

RoadGraph project_region(const OsmRoads& roads, const LocalFrame& frame, const MapRegion& box) {
  const GeoBox geo = geo_bounds(box, frame);
  const std::size_t n = roads.node_ids.size();
  std::vector<Vec2> xy(n);
  std::vector<char> done(n, 0);
  std::vector<char> kept_way(roads.ways.size(), 0);
  std::vector<std::uint32_t> remap(n, kUnset);
  for (std::size_t i = 0; i < roads.ways.size(); ++i)
    if (meets(roads, roads.ways[i], box, geo, frame, xy, done)) {
      kept_way[i] = 1;
      for (const auto v : roads.ways[i].nodes) remap[v] = 0;
    }
  RoadGraph g;
  g.stats = roads.stats;
  for (std::uint32_t v = 0; v < n; ++v) {  // in the file's order, as a whole-map read numbers them
    if (remap[v] == kUnset) continue;
    if (!done[v]) {
      const Eigen::Vector3d p = frame.forward({roads.lat[v], roads.lon[v], frame.origin().alt});
      xy[v] = {p.x(), p.y()};
    }
    remap[v] = g.add_node(xy[v], roads.node_ids[v]);
  }
  for (std::size_t i = 0; i < roads.ways.size(); ++i) {
    if (!kept_way[i]) continue;
    Way w = roads.ways[i];
    for (auto& v : w.nodes) v = remap[v];
    g.add_way(std::move(w));
  }
  g.finalize();
  return g;
}

}  // namespace

RoadGraph project(const OsmRoads& roads, const LocalFrame& frame, const std::optional<MapRegion>& region) {
  if (region) return project_region(roads, frame, *region);
  RoadGraph g;
  g.stats = roads.stats;
  g.nodes.reserve(roads.node_ids.size());
  g.node_ids.reserve(roads.node_ids.size());
  for (std::size_t i = 0; i < roads.node_ids.size(); ++i) {
    const Eigen::Vector3d p = frame.forward({roads.lat[i], roads.lon[i], frame.origin().alt});
    g.add_node({p.x(), p.y()}, roads.node_ids[i]);
  }
  for (const auto& w : roads.ways) g.add_way(w);
  g.finalize();
  return g;
}

}  // namespace dgkit::map
