#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "dgkit/map/graph.hpp"

namespace dgkit::map {

namespace {

struct ClassInfo {
  const char* name;
  RoadClass cls;
  double width;  // m, carriageway default
};
constexpr ClassInfo kClasses[] = {
    {"motorway", RoadClass::kMotorway, 11.0},
    {"trunk", RoadClass::kTrunk, 10.0},
    {"primary", RoadClass::kPrimary, 9.0},
    {"secondary", RoadClass::kSecondary, 8.0},
    {"tertiary", RoadClass::kTertiary, 7.0},
    {"unclassified", RoadClass::kUnclassified, 6.0},
    {"residential", RoadClass::kResidential, 6.0},
    {"living_street", RoadClass::kLivingStreet, 5.0},
    {"service", RoadClass::kService, 4.0},
    {"track", RoadClass::kTrack, 3.0},
    {"road", RoadClass::kRoad, 6.0},
};

double wrap(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

}  // namespace

std::string_view to_string(RoadClass c) {
  for (const auto& k : kClasses)
    if (k.cls == c) return k.name;
  return "road";
}

bool parse_road_class(std::string_view hw, RoadClass& out) {
  constexpr std::string_view kLink = "_link";
  if (hw.size() > kLink.size() && hw.substr(hw.size() - kLink.size()) == kLink)
    hw = hw.substr(0, hw.size() - kLink.size());
  for (const auto& k : kClasses)
    if (hw == k.name) {
      out = k.cls;
      return true;
    }
  return false;
}

double default_width(RoadClass c) {
  for (const auto& k : kClasses)
    if (k.cls == c) return k.width;
  return 6.0;
}

Direction parse_direction(const char* oneway, const char* junction, RoadClass c) {
  const auto is = [](const char* s, std::initializer_list<const char*> vals) {
    if (s == nullptr) return false;
    for (const char* v : vals)
      if (std::strcmp(s, v) == 0) return true;
    return false;
  };
  if (is(oneway, {"yes", "true", "1"})) return Direction::kForward;
  if (is(oneway, {"-1", "reverse"})) return Direction::kBackward;
  if (is(oneway, {"no", "false", "0"})) return Direction::kBoth;
  if (is(junction, {"roundabout", "circular"})) return Direction::kForward;
  if (c == RoadClass::kMotorway && oneway == nullptr) return Direction::kForward;
  return Direction::kBoth;
}

std::uint32_t RoadGraph::add_node(Vec2 p, std::int64_t osm_id) {
  nodes.push_back(p);
  node_ids.push_back(osm_id);
  return static_cast<std::uint32_t>(nodes.size() - 1);
}

void RoadGraph::add_way(Way way) {
  const auto w = static_cast<std::uint32_t>(ways.size());
  for (std::size_t i = 0; i + 1 < way.nodes.size(); ++i) {
    const std::uint32_t a = way.nodes[i], b = way.nodes[i + 1];
    const double len = std::hypot(nodes[b].x - nodes[a].x, nodes[b].y - nodes[a].y);
    if (way.direction != Direction::kBackward) edges.push_back({a, b, w, len});
    if (way.direction != Direction::kForward) edges.push_back({b, a, w, len});
  }
  ways.push_back(std::move(way));
}

void RoadGraph::finalize(double cell_m) {
  out_edges.assign(nodes.size(), {});
  in_edges.assign(nodes.size(), {});
  for (std::uint32_t e = 0; e < edges.size(); ++e) {
    out_edges[edges[e].from].push_back(e);
    in_edges[edges[e].to].push_back(e);
  }
  cell_ = cell_m;
  grid_.clear();
  cols_ = rows_ = 0;
  if (nodes.empty()) return;
  double max_x = nodes[0].x, max_y = nodes[0].y;
  min_x_ = nodes[0].x;
  min_y_ = nodes[0].y;
  for (const auto& p : nodes) {
    min_x_ = std::min(min_x_, p.x);
    min_y_ = std::min(min_y_, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
  }
  // At most ~1M cells: a map with one node far away (fuzz_osm: a node at the other end of the
  // country) would otherwise ask for billions. Matching visits every cell within its radius,
  // so the cell size changes the speed only, never the result.
  constexpr double kMaxCells = 1 << 20;
  while (((max_x - min_x_) / cell_ + 1) * ((max_y - min_y_) / cell_ + 1) > kMaxCells) cell_ *= 2;
  cols_ = static_cast<int>((max_x - min_x_) / cell_) + 1;
  rows_ = static_cast<int>((max_y - min_y_) / cell_) + 1;
  grid_.assign(static_cast<std::size_t>(cols_) * rows_, {});
  for (std::uint32_t e = 0; e < edges.size(); ++e) {
    const Vec2 a = nodes[edges[e].from], b = nodes[edges[e].to];
    const int c0 = static_cast<int>((std::min(a.x, b.x) - min_x_) / cell_);
    const int c1 = static_cast<int>((std::max(a.x, b.x) - min_x_) / cell_);
    const int r0 = static_cast<int>((std::min(a.y, b.y) - min_y_) / cell_);
    const int r1 = static_cast<int>((std::max(a.y, b.y) - min_y_) / cell_);
    if (static_cast<std::int64_t>(r1 - r0 + 1) * (c1 - c0 + 1) <= 64) {  // a usual edge: its box
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) grid_[static_cast<std::size_t>(r) * cols_ + c].push_back(e);
      continue;
    }
    // A long diagonal edge: the cells along it, not its whole box (quadratic in its length).
    // Samples every half cell and their 3x3 neighbourhoods hold every cell the edge touches.
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int steps = static_cast<int>(std::ceil(len / (0.5 * cell_)));
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      const int c = static_cast<int>((a.x + t * (b.x - a.x) - min_x_) / cell_);
      const int r = static_cast<int>((a.y + t * (b.y - a.y) - min_y_) / cell_);
      for (int rr = std::max(0, r - 1); rr <= std::min(rows_ - 1, r + 1); ++rr)
        for (int cc = std::max(0, c - 1); cc <= std::min(cols_ - 1, c + 1); ++cc) {
          auto& cell = grid_[static_cast<std::size_t>(rr) * cols_ + cc];
          if (cell.empty() || cell.back() != e) cell.push_back(e);
        }
    }
  }
}

Vec2 RoadGraph::point_on(const Match& m) const {
  const Vec2 a = nodes[edges[m.edge].from], b = nodes[edges[m.edge].to];
  return {a.x + m.t * (b.x - a.x), a.y + m.t * (b.y - a.y)};
}

std::optional<Match> RoadGraph::match(Vec2 p, double yaw, double max_dist, double max_angle,
                                      double heading_weight) const {
  if (grid_.empty()) return std::nullopt;
  const int c0 = std::max(0, static_cast<int>(std::floor((p.x - max_dist - min_x_) / cell_)));
  const int c1 = std::min(cols_ - 1, static_cast<int>(std::floor((p.x + max_dist - min_x_) / cell_)));
  const int r0 = std::max(0, static_cast<int>(std::floor((p.y - max_dist - min_y_) / cell_)));
  const int r1 = std::min(rows_ - 1, static_cast<int>(std::floor((p.y + max_dist - min_y_) / cell_)));
  std::optional<Match> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c)
      for (const std::uint32_t e : grid_[static_cast<std::size_t>(r) * cols_ + c]) {
        const Vec2 a = nodes[edges[e].from], b = nodes[edges[e].to];
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0.0;
        t = std::clamp(t, 0.0, 1.0);
        const double qx = a.x + t * dx, qy = a.y + t * dy;
        const double d = std::hypot(p.x - qx, p.y - qy);
        if (d > max_dist) continue;
        double angle = 0.0;
        if (yaw > -10.0) {
          angle = std::abs(wrap(std::atan2(dy, dx) - yaw));
          if (angle > max_angle) continue;
        }
        const double cost = d + heading_weight * angle;
        if (cost < best_cost) {
          best_cost = cost;
          best = Match{e, t, {qx, qy}, d};
        }
      }
  return best;
}

std::string describe(const MapStats& s) {
  if (s.odr_roads > 0)
    return "OpenDRIVE: " + std::to_string(s.odr_roads) + " roads (" + std::to_string(s.drivable_ways) +
           " with driving lanes), " + std::to_string(s.odr_junctions) + " junctions, " +
           std::to_string(s.odr_contacts) + " road contacts (" + std::to_string(s.odr_contacts_missing) +
           " links naming roads not in the file); " + std::to_string(s.nodes) + " graph nodes; " +
           (s.file_frame ? "in the file's own inertial frame" : "placed through its <geoReference>");
  std::string out = std::to_string(s.nodes) + " nodes, " + std::to_string(s.ways) + " ways (" +
                    std::to_string(s.highway_ways) + " highway, " + std::to_string(s.drivable_ways) + " drivable), " +
                    std::to_string(s.relations) + " relations";
  if (s.has_bounds) out += "; " + std::to_string(s.nodes_outside_bounds) + " nodes outside <bounds>";
  out += "; " + std::to_string(s.missing_node_refs) + " missing node references in " +
         std::to_string(s.ways_with_missing_nodes) + " drivable ways (" + std::to_string(s.ways_dropped) +
         " dropped, " + std::to_string(s.ways_split) + " extra pieces from splits)";
  out += "; " + std::to_string(s.relation_members_missing) + " of " + std::to_string(s.relation_members) +
         " relation members not in the file";
  return out;
}

}  // namespace dgkit::map
