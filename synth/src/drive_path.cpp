// The route of dgsynth's vehicle (drive_path.hpp): shortest paths on the road graph, and the
// reference path along them (lane offset, rounded corners, curvature, stops, speed profile).
#include "drive_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>
#include <unordered_map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::synth::detail {

using map::Direction;
using map::RoadGraph;
using map::Vec2;

namespace {

constexpr double kSampleM = 0.5;       // reference path spacing (m)
constexpr double kSmoothSigmaM = 2.5;  // corner rounding of the graph polyline (m)
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Dijkstra from start over the directed edges; ban_first_to forbids the first edge to that
// node (no U-turn where two legs join). Returns (distance, edge taken into each node).
struct Paths {
  std::vector<double> dist;
  std::vector<std::uint32_t> via;
};
Paths dijkstra(const RoadGraph& g, std::uint32_t start, std::uint32_t ban_first_to) {
  Paths p{std::vector<double>(g.nodes.size(), std::numeric_limits<double>::infinity()),
          std::vector<std::uint32_t>(g.nodes.size(), kNone)};
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  p.dist[start] = 0.0;
  q.push({0.0, start});
  while (!q.empty()) {
    const auto [d, n] = q.top();
    q.pop();
    if (d > p.dist[n]) continue;
    for (std::uint32_t e : g.out_edges[n]) {
      const auto& E = g.edges[e];
      if (n == start && E.to == ban_first_to) continue;
      const double nd = d + E.length;
      if (nd < p.dist[E.to]) {
        p.dist[E.to] = nd;
        p.via[E.to] = e;
        q.push({nd, E.to});
      }
    }
  }
  return p;
}

std::vector<std::uint32_t> edges_to(const RoadGraph& g, const Paths& p, std::uint32_t goal) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t n = goal; p.via[n] != kNone; n = g.edges[p.via[n]].from) out.push_back(p.via[n]);
  std::reverse(out.begin(), out.end());
  return out;
}

std::uint32_t nearest_node(const RoadGraph& g, Vec2 q) {
  std::uint32_t best = kNone;
  double bd = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
    if (g.out_edges[i].empty()) continue;
    const double d = std::hypot(g.nodes[i].x - q.x, g.nodes[i].y - q.y);
    if (d < bd) bd = d, best = i;
  }
  return best;
}

// Distinct neighbours of a node (both directions): 3 or more make a junction.
std::size_t degree(const RoadGraph& g, std::uint32_t n) {
  std::set<std::uint32_t> nb;
  for (std::uint32_t e : g.out_edges[n]) nb.insert(g.edges[e].to);
  for (std::uint32_t e : g.in_edges[n]) nb.insert(g.edges[e].from);
  return nb.size();
}

}  // namespace

namespace {

// One try of plan_route from the start node `at`: legs chained until long enough or stranded.
RoutePlan plan_from(const RoadGraph& g, const DriveOptions& o, Rng& rng, double needed_m,
                    const std::vector<std::uint32_t>& usable, std::uint32_t at) {
  RoutePlan r;
  std::uint32_t prev = kNone;
  bool first_goal = true;
  for (int attempt = 0; r.length < needed_m && attempt < 2000; ++attempt) {
    Paths p = dijkstra(g, at, prev);
    std::uint32_t goal = kNone;
    if (first_goal && o.to) {
      goal = nearest_node(g, *o.to);
      if (!std::isfinite(p.dist[goal])) {
        p = dijkstra(g, at, kNone);
        if (!std::isfinite(p.dist[goal]))
          throw DataError("no drivable route from the node nearest to route_from to the one nearest to route_to");
      }
    } else {
      std::vector<std::uint32_t> far;
      for (std::uint32_t n : usable)
        if (std::isfinite(p.dist[n]) && p.dist[n] > 50.0) far.push_back(n);
      if (far.empty()) {
        p = dijkstra(g, at, kNone);  // a dead end: allow the U-turn
        for (std::uint32_t n : usable)
          if (std::isfinite(p.dist[n]) && p.dist[n] > 50.0) far.push_back(n);
      }
      if (far.empty()) {
        if (r.legs == 0) {  // stranded at the start: try another start
          at = usable[rng.below(usable.size())];
          continue;
        }
        break;
      }
      goal = far[rng.below(far.size())];
    }
    first_goal = false;
    const auto leg = edges_to(g, p, goal);
    if (leg.empty()) continue;
    for (std::uint32_t e : leg) r.length += g.edges[e].length;
    r.edges.insert(r.edges.end(), leg.begin(), leg.end());
    ++r.legs;
    prev = g.edges[leg.back()].from;
    at = goal;
  }
  return r;
}

}  // namespace

RoutePlan plan_route(const RoadGraph& g, const DriveOptions& o, Rng& rng, double needed_m) {
  std::vector<std::uint32_t> usable;
  for (std::uint32_t i = 0; i < g.nodes.size(); ++i)
    if (!g.out_edges[i].empty()) usable.push_back(i);
  if (usable.empty()) throw DataError("the road graph has no drivable edges");
  RoutePlan r =
      plan_from(g, o, rng, needed_m, usable, o.from ? nearest_node(g, *o.from) : usable[rng.below(usable.size())]);
  // A random start that strands the drive in a corner of the map: start elsewhere (a given
  // start is kept, and its error reported).
  for (int retry = 0; !o.from && r.length < needed_m && retry < 50; ++retry)
    r = plan_from(g, o, rng, needed_m, usable, usable[rng.below(usable.size())]);
  if (r.length < needed_m)
    throw DataError("the road graph has no connected route long enough for the drive (" +
                    text::format_double(std::round(r.length)) + " m found, " +
                    text::format_double(std::round(needed_m)) + " m needed)");
  return r;
}

namespace {

// The route's centre line resampled every kSampleM, with the lane offset of each sample's edge
// (+ = left of travel) and the samples of the junctions where the vehicle is to stop.
struct CentreLine {
  std::vector<Vec2> c;
  std::vector<double> off, width;
  std::vector<std::size_t> junctions;  // the stops
  std::vector<RouteJunction> all;      // every junction passed
};

// The junction at the start of route edge i: its node, and a road leaving it that is neither
// the route's next edge nor the way back.
RouteJunction junction_at(const RoadGraph& g, const RoutePlan& r, std::size_t i, double side, std::size_t sample) {
  const auto& E = g.edges[r.edges[i]];
  RouteJunction j;
  j.sample = sample;
  j.node = g.nodes[E.from];
  j.graph_node = E.from;
  const std::uint32_t back = g.edges[r.edges[i - 1]].from;
  for (std::uint32_t e : g.out_edges[E.from]) {
    const auto& X = g.edges[e];
    if (e == r.edges[i] || X.to == back) continue;
    const Vec2 b = g.nodes[X.to];
    const double len = std::hypot(b.x - j.node.x, b.y - j.node.y);
    if (len < 1.0) continue;
    const auto& W = g.ways[X.way];
    const double width = W.width_m > 0 ? W.width_m : map::default_width(W.cls);
    j.has_exit = true;
    j.exit_dir = {(b.x - j.node.x) / len, (b.y - j.node.y) / len};
    j.exit_lane_m = W.direction == Direction::kBoth ? side * width / 4.0 : 0.0;
    break;
  }
  return j;
}

CentreLine centre_line(const RoadGraph& g, const RoutePlan& r, const DriveOptions& o, Rng& rng) {
  CentreLine l;
  const double side = o.drive_left ? 1.0 : -1.0;  // + = left of travel
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    const auto& E = g.edges[r.edges[i]];
    const auto& W = g.ways[E.way];
    const double width = W.width_m > 0 ? W.width_m : map::default_width(W.cls);
    const double lane = W.direction == Direction::kBoth ? side * width / 4.0 : 0.0;
    const Vec2 a = g.nodes[E.from], b = g.nodes[E.to];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-6) continue;
    if (i > 0 && degree(g, E.from) >= 3) {
      if (rng.uniform() < o.stop_probability) l.junctions.push_back(l.c.size());
      l.all.push_back(junction_at(g, r, i, side, l.c.size()));
    }
    const int n = std::max(1, static_cast<int>(std::ceil(len / kSampleM)));
    for (int k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / n;
      l.c.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
      l.off.push_back(lane);
      l.width.push_back(width);
    }
    if (i + 1 == r.edges.size()) {
      l.c.push_back(b);
      l.off.push_back(lane);
      l.width.push_back(width);
    }
  }
  return l;
}

// Gaussian smoothing of the centre line and its offsets (rounds the corners of the OSM
// polyline; ends held).
void smooth(const CentreLine& l, std::vector<Vec2>& sm, std::vector<double>& soff) {
  const std::size_t n = l.c.size();
  const int half = static_cast<int>(std::ceil(3.0 * kSmoothSigmaM / kSampleM));
  std::vector<double> w(static_cast<std::size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) {
    const double u = k * kSampleM / kSmoothSigmaM;
    w[static_cast<std::size_t>(k + half)] = std::exp(-0.5 * u * u);
  }
  sm.resize(n);
  soff.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double sx = 0, sy = 0, so = 0, sw = 0;
    for (int k = -half; k <= half; ++k) {
      const long j = std::clamp(static_cast<long>(i) + k, 0L, static_cast<long>(n) - 1);
      const double wk = w[static_cast<std::size_t>(k + half)];
      sx += wk * l.c[static_cast<std::size_t>(j)].x;
      sy += wk * l.c[static_cast<std::size_t>(j)].y;
      so += wk * l.off[static_cast<std::size_t>(j)];
      sw += wk;
    }
    sm[i] = {sx / sw, sy / sw};
    soff[i] = so / sw;
  }
}

// The lane path: the smoothed centre line moved by its offset along its left normal; its arc
// length.
void offset_path(const std::vector<Vec2>& sm, const std::vector<double>& soff, RefPath& rp) {
  const std::size_t n = sm.size();
  rp.p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? i : i + 1;
    double tx = sm[b].x - sm[a].x, ty = sm[b].y - sm[a].y;
    const double tl = std::hypot(tx, ty);
    if (tl > 0) tx /= tl, ty /= tl;
    rp.p[i] = {sm[i].x - ty * soff[i], sm[i].y + tx * soff[i]};  // left normal (-ty, tx)
  }
  rp.s.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    rp.s[i] = rp.s[i - 1] + std::hypot(rp.p[i].x - rp.p[i - 1].x, rp.p[i].y - rp.p[i - 1].y);
}

// Curvature: turning angle over arc length, over a +-2 m baseline.
void curvature(RefPath& rp) {
  const std::size_t n = rp.p.size();
  rp.kappa.assign(n, 0.0);
  const std::size_t kb = 4;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= kb ? i - kb : 0, b = std::min(n - 1, i + kb);
    if (b <= i || a >= i) continue;
    const double h1 = std::atan2(rp.p[i].y - rp.p[a].y, rp.p[i].x - rp.p[a].x);
    const double h2 = std::atan2(rp.p[b].y - rp.p[i].y, rp.p[b].x - rp.p[i].x);
    const double ds = 0.5 * (rp.s[b] - rp.s[a]);
    if (ds > 1e-6) rp.kappa[i] = wrap_angle(h2 - h1) / ds;
  }
}

// A profile's braking and acceleration limits: backwards, the speed from which max_decel still
// reaches the next sample's; forwards, the speed max_accel reaches from the last one.
void limit_decelerations(const VehicleParams& v, const std::vector<double>& s, std::vector<double>& vm) {
  for (std::size_t i = vm.size() - 1; i-- > 0;)
    vm[i] = std::min(vm[i], std::sqrt(vm[i + 1] * vm[i + 1] + 2.0 * v.max_decel * (s[i + 1] - s[i])));
}
void limit_accelerations(const VehicleParams& v, const std::vector<double>& s, std::vector<double>& vm) {
  limit_decelerations(v, s, vm);
  for (std::size_t i = 1; i < vm.size(); ++i)
    vm[i] = std::min(vm[i], std::sqrt(vm[i - 1] * vm[i - 1] + 2.0 * v.max_accel * (s[i] - s[i - 1])));
}

// Speed profile: lateral acceleration limit, stops (the junctions, the end), a start at rest or
// at most start_speed, then braking and acceleration limits.
void speed_profile(const VehicleParams& v, double start_speed, const std::vector<std::size_t>& junctions, RefPath& rp) {
  const std::size_t n = rp.p.size();
  rp.vmax.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    rp.vmax[i] = std::min(v.cruise_speed, std::sqrt(v.max_lateral_accel / std::max(std::abs(rp.kappa[i]), 1e-9)));
  rp.vfree = rp.vmax;
  rp.vfree[n - 1] = 0.0;  // other traffic stops at the route's end too
  rp.stops = junctions;
  rp.stops.push_back(n - 1);  // the end of the route
  for (std::size_t i : rp.stops) rp.vmax[i] = 0.0;
  rp.vmax[0] = std::min(rp.vmax[0], start_speed);  // 0: start at rest
  limit_accelerations(v, rp.s, rp.vmax);
  limit_decelerations(v, rp.s, rp.vfree);
}

}  // namespace

namespace {

// Which junctions have a traffic light (their own random stream, so that a drive without
// lights draws what it drew before lights existed; a junction the route meets again keeps its
// first draw); a junction with a light has no random stop.
void place_lights(const DriveOptions& o, const RefPath& rp, CentreLine& line) {
  if (!(o.traffic.light_probability > 0)) return;
  Rng rng(o.seed, 0x7121A5u);
  std::unordered_map<std::uint32_t, bool> drawn;  // per junction node met so far
  for (RouteJunction& j : line.all) {
    const auto seen = drawn.find(j.graph_node);
    const bool lit = seen != drawn.end() ? seen->second : rng.uniform() < o.traffic.light_probability;
    if (seen == drawn.end()) drawn.emplace(j.graph_node, lit);
    const bool room = rp.s[j.sample] - o.traffic.stop_line_m > 5.0;  // a stop line on the route
    j.light = lit && room;
    if (j.light) std::erase(line.junctions, j.sample);
  }
}

}  // namespace

RefPath build_path(const RoadGraph& g, const RoutePlan& r, const DriveOptions& o, Rng& rng) {
  CentreLine line = centre_line(g, r, o, rng);
  std::vector<Vec2> sm;
  RefPath rp;
  smooth(line, sm, rp.lane_off);
  offset_path(sm, rp.lane_off, rp);
  curvature(rp);
  place_lights(o, rp, line);
  speed_profile(o.vehicle, o.start_speed, line.junctions, rp);
  rp.width = std::move(line.width);
  rp.junctions = std::move(line.all);
  return rp;
}

double free_profile_at(const RefPath& rp, double s) {
  if (s >= rp.s.back()) return 0.0;
  return std::max(0.0, sample_at(rp, rp.vfree, s));
}

double sample_at(const RefPath& rp, const std::vector<double>& v, double s) {
  if (s <= rp.s.front()) return v.front();
  if (s >= rp.s.back()) return v.back();
  const auto it = std::upper_bound(rp.s.begin(), rp.s.end(), s);
  const std::size_t b = static_cast<std::size_t>(it - rp.s.begin()), a = b - 1;
  const double w = (s - rp.s[a]) / std::max(rp.s[b] - rp.s[a], 1e-9);
  return v[a] + w * (v[b] - v[a]);
}

double heading_at(const RefPath& rp, double s) {
  const Vec2 a = point_at(rp, s - 1.0, 0.0), b = point_at(rp, s + 1.0, 0.0);
  return std::atan2(b.y - a.y, b.x - a.x);
}

double profile_at(const RefPath& rp, double s) {
  if (s >= rp.s.back()) return 0.0;
  const auto it = std::upper_bound(rp.s.begin(), rp.s.end(), s);
  const std::size_t b = static_cast<std::size_t>(it - rp.s.begin());
  if (b == 0) return rp.vmax.front();
  const std::size_t a = b - 1;
  const double w = (s - rp.s[a]) / std::max(rp.s[b] - rp.s[a], 1e-9);
  return rp.vmax[a] + w * (rp.vmax[b] - rp.vmax[a]);
}

Vec2 point_at(const RefPath& rp, double s, double lat) {
  s = std::clamp(s, 0.0, rp.s.back());
  auto it = std::upper_bound(rp.s.begin(), rp.s.end(), s);
  std::size_t b = std::min(static_cast<std::size_t>(it - rp.s.begin()), rp.s.size() - 1);
  if (b == 0) b = 1;
  const std::size_t a = b - 1;
  const double len = std::max(rp.s[b] - rp.s[a], 1e-9), w = (s - rp.s[a]) / len;
  const double tx = (rp.p[b].x - rp.p[a].x) / len, ty = (rp.p[b].y - rp.p[a].y) / len;
  return {rp.p[a].x + w * (rp.p[b].x - rp.p[a].x) - ty * lat, rp.p[a].y + w * (rp.p[b].y - rp.p[a].y) + tx * lat};
}

}  // namespace dgkit::synth::detail
