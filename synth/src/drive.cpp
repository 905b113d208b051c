// The vehicle of dgsynth (drive.hpp): routes, lane offset, speed profile, controllers and the
// kinematic bicycle model.
#include "dgkit/synth/drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "drive_random.hpp"

namespace dgkit::synth {

namespace {

using rasterize::Direction;
using rasterize::RoadGraph;
using rasterize::Vec2;

constexpr double kSampleM = 0.5;       // reference path spacing (m)
constexpr double kSmoothSigmaM = 2.5;  // corner rounding of the graph polyline (m)
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

using detail::Rng;

std::string field_rule(const char* field, double v, const char* rule) {
  return std::string(field) + " = " + text::format_double(v) + ": " + rule;
}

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

struct RoutePlan {
  std::vector<std::uint32_t> edges;
  double length = 0.0;
  std::int64_t legs = 0;
};

RoutePlan plan_route(const RoadGraph& g, const DriveOptions& o, Rng& rng, double needed_m) {
  std::vector<std::uint32_t> usable;
  for (std::uint32_t i = 0; i < g.nodes.size(); ++i)
    if (!g.out_edges[i].empty()) usable.push_back(i);
  if (usable.empty()) throw DataError("the road graph has no drivable edges");
  RoutePlan r;
  std::uint32_t at = o.from ? nearest_node(g, *o.from) : usable[rng.below(usable.size())];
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
  if (r.length < needed_m)
    throw DataError("the road graph has no connected route long enough for the drive (" +
                    text::format_double(std::round(r.length)) + " m found, " +
                    text::format_double(std::round(needed_m)) + " m needed)");
  return r;
}

struct RefPath {
  std::vector<Vec2> p;             // lane-offset path
  std::vector<double> s;           // arc length along p
  std::vector<double> kappa;       // curvature (1/m)
  std::vector<double> vmax;        // speed profile
  std::vector<std::size_t> stops;  // sample indices where the vehicle stops
};

RefPath build_path(const RoadGraph& g, const RoutePlan& r, const DriveOptions& o, Rng& rng) {
  // Centre line resampled every kSampleM with the lane offset of its edge; junction samples.
  std::vector<Vec2> c;
  std::vector<double> off;
  std::vector<std::size_t> junction_samples;
  const double side = o.drive_left ? 1.0 : -1.0;  // + = left of travel
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    const auto& E = g.edges[r.edges[i]];
    const auto& W = g.ways[E.way];
    const double width = W.width_m > 0 ? W.width_m : rasterize::default_width(W.cls);
    const double lane = W.direction == Direction::kBoth ? side * width / 4.0 : 0.0;
    const Vec2 a = g.nodes[E.from], b = g.nodes[E.to];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-6) continue;
    if (i > 0 && degree(g, E.from) >= 3 && rng.uniform() < o.stop_probability) junction_samples.push_back(c.size());
    const int n = std::max(1, static_cast<int>(std::ceil(len / kSampleM)));
    for (int k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / n;
      c.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
      off.push_back(lane);
    }
    if (i + 1 == r.edges.size()) {
      c.push_back(b);
      off.push_back(lane);
    }
  }
  const std::size_t n = c.size();
  // Gaussian smoothing (rounds the corners of the OSM polyline; ends held).
  const int half = static_cast<int>(std::ceil(3.0 * kSmoothSigmaM / kSampleM));
  std::vector<double> w(static_cast<std::size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) {
    const double u = k * kSampleM / kSmoothSigmaM;
    w[static_cast<std::size_t>(k + half)] = std::exp(-0.5 * u * u);
  }
  std::vector<Vec2> sm(n);
  std::vector<double> soff(n);
  for (std::size_t i = 0; i < n; ++i) {
    double sx = 0, sy = 0, so = 0, sw = 0;
    for (int k = -half; k <= half; ++k) {
      const long j = std::clamp(static_cast<long>(i) + k, 0L, static_cast<long>(n) - 1);
      const double wk = w[static_cast<std::size_t>(k + half)];
      sx += wk * c[static_cast<std::size_t>(j)].x;
      sy += wk * c[static_cast<std::size_t>(j)].y;
      so += wk * off[static_cast<std::size_t>(j)];
      sw += wk;
    }
    sm[i] = {sx / sw, sy / sw};
    soff[i] = so / sw;
  }
  RefPath rp;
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
  // Curvature: turning angle over arc length, over a +-2 m baseline.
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
  // Speed profile: lateral acceleration limit, stops, then braking and acceleration limits.
  const VehicleParams& v = o.vehicle;
  rp.vmax.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    rp.vmax[i] = std::min(v.cruise_speed, std::sqrt(v.max_lateral_accel / std::max(std::abs(rp.kappa[i]), 1e-9)));
  rp.stops = junction_samples;
  rp.stops.push_back(n - 1);  // the end of the route
  for (std::size_t i : rp.stops) rp.vmax[i] = 0.0;
  rp.vmax[0] = 0.0;  // start at rest
  for (std::size_t i = n - 1; i-- > 0;)
    rp.vmax[i] =
        std::min(rp.vmax[i], std::sqrt(rp.vmax[i + 1] * rp.vmax[i + 1] + 2.0 * v.max_decel * (rp.s[i + 1] - rp.s[i])));
  for (std::size_t i = 1; i < n; ++i)
    rp.vmax[i] =
        std::min(rp.vmax[i], std::sqrt(rp.vmax[i - 1] * rp.vmax[i - 1] + 2.0 * v.max_accel * (rp.s[i] - rp.s[i - 1])));
  return rp;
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

// Point at arc length s, offset by lat metres to the left of the path.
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

}  // namespace

std::string VehicleParams::check() const {
  if (!(wheelbase_m > 0.5 && wheelbase_m < 10)) return field_rule("wheelbase_m", wheelbase_m, "must be in (0.5, 10) m");
  if (!(max_steer_rad > 0 && max_steer_rad < 1.2))
    return field_rule("max_steer_rad", max_steer_rad, "must be in (0, 1.2) rad");
  if (!(max_steer_rate > 0)) return field_rule("max_steer_rate", max_steer_rate, "must be > 0");
  if (!(max_accel > 0 && max_decel > 0))
    return field_rule("max_accel/max_decel", std::min(max_accel, max_decel), "must be > 0");
  if (!(max_lateral_accel > 0)) return field_rule("max_lateral_accel", max_lateral_accel, "must be > 0");
  if (!(cruise_speed > 0 && cruise_speed <= 40))
    return field_rule("cruise_speed", cruise_speed, "must be in (0, 40] m/s");
  return {};
}

std::string DriveOptions::check() const {
  if (!(duration_s > 0 && duration_s <= 36000)) return field_rule("duration_s", duration_s, "must be in (0, 36000] s");
  if (!(step_hz >= 10 && step_hz <= 10000)) return field_rule("step_hz", step_hz, "must be in [10, 10000]");
  if (!(lateral_noise_m >= 0 && lateral_noise_m < 2))
    return field_rule("lateral_noise_m", lateral_noise_m, "must be in [0, 2) m");
  if (!(lateral_noise_tau_s > 0)) return field_rule("lateral_noise_tau_s", lateral_noise_tau_s, "must be > 0");
  if (!(stop_probability >= 0 && stop_probability <= 1))
    return field_rule("stop_probability", stop_probability, "must be in [0, 1]");
  if (!(stop_duration_s >= 0)) return field_rule("stop_duration_s", stop_duration_s, "must be >= 0");
  if (std::string e = vehicle.check(); !e.empty()) return "vehicle." + e;
  return {};
}

Drive simulate_drive(const RoadGraph& g, const DriveOptions& o) {
  throw_if_invalid(o.check());
  Rng rng(o.seed);
  const VehicleParams& vp = o.vehicle;
  const RoutePlan plan = plan_route(g, o, rng, vp.cruise_speed * o.duration_s + 60.0);
  const RefPath rp = build_path(g, plan, o, rng);

  Drive d;
  d.step_s = 1.0 / o.step_hz;
  d.route = rp.p;
  d.route_speed = rp.vmax;
  d.route_legs = plan.legs;
  d.stops = static_cast<std::int64_t>(rp.stops.size());
  const double dt = d.step_s;
  const std::size_t steps = static_cast<std::size_t>(std::ceil(o.duration_s * o.step_hz - 1e-9)) + 1;
  d.states.reserve(steps);

  // Start on the path, heading along it, at rest.
  VehicleState s;
  s.x = rp.p[0].x;
  s.y = rp.p[0].y;
  const Vec2 ahead = point_at(rp, 2.0, 0.0);
  double yaw = std::atan2(ahead.y - s.y, ahead.x - s.x);  // unwrapped
  double v = 0.0, steer = 0.0, arc = 0.0, lat_noise = 0.0, pitch = 0.0, roll = 0.0;
  std::size_t next_stop = 0, near = 0;
  double hold_until = -1.0;
  const double v_cruise = vp.cruise_speed;
  double resume_s = 0.0;
  const double ou_a = std::exp(-dt / o.lateral_noise_tau_s);
  const double ou_b = o.lateral_noise_m * std::sqrt(1.0 - ou_a * ou_a);
  const double lp = 1.0 - std::exp(-dt / 0.3);  // body pitch/roll low-pass
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    // Where along the path the vehicle is: nearest sample in a window ahead of the last.
    {
      double best = std::numeric_limits<double>::infinity();
      const std::size_t lo = near >= 20 ? near - 20 : 0, hi = std::min(rp.p.size(), near + 60);
      for (std::size_t i = lo; i < hi; ++i) {
        const double dd = std::hypot(rp.p[i].x - s.x, rp.p[i].y - s.y);
        if (dd < best) best = dd, near = i;
      }
      arc = rp.s[near];
    }
    // Longitudinal: follow the profile a little ahead; stops are held for stop_duration_s.
    double a;
    while (next_stop < rp.stops.size() && rp.s[rp.stops[next_stop]] < arc - 3.0 && t > hold_until) ++next_stop;
    const bool at_stop = next_stop < rp.stops.size() && std::abs(rp.s[rp.stops[next_stop]] - arc) < 4.0 && v < 0.3;
    if (hold_until >= 0 && t < hold_until) {
      a = -v / dt;
    } else if (at_stop && hold_until < 0) {
      hold_until = t + o.stop_duration_s;
      a = -v / dt;
    } else {
      if (hold_until >= 0 && t >= hold_until) {
        hold_until = -1.0;
        resume_s = rp.s[rp.stops[next_stop]];
        ++next_stop;
      }
      const bool final_stop =
          next_stop + 1 >= rp.stops.size() && next_stop < rp.stops.size() && rp.s.back() - arc < 4.0;
      // The profile's minimum over the look-ahead, the current steering's curvature limit,
      // and braking to rest 1 m before the next stop (the look-ahead never passes it).
      double vref = final_stop ? 0.0 : v_cruise;
      const double look = 0.5 * v + 1.0;
      const double from = std::max(arc, resume_s);  // past a stop just held: its zero is behind
      for (double ds = 0.5; ds <= look + 0.5 + 1e-9; ds += 0.5) vref = std::min(vref, profile_at(rp, from + ds));
      vref =
          std::min(vref, std::sqrt(vp.max_lateral_accel * vp.wheelbase_m / std::max(std::abs(std::tan(steer)), 1e-9)));
      if (next_stop < rp.stops.size()) {
        const double to_stop = rp.s[rp.stops[next_stop]] - arc - 1.0;
        vref = std::min(vref, std::sqrt(2.0 * 0.8 * vp.max_decel * std::max(to_stop, 0.0)));
      }
      vref = std::max(vref, 0.0);
      a = std::clamp(2.0 * (vref - v), -vp.max_decel, vp.max_accel);
    }
    a = std::max(a, -v / dt);  // never backwards
    // Lateral: pure pursuit of the lane centre plus the lane-keeping noise.
    lat_noise = ou_a * lat_noise + ou_b * rng.normal();
    const double ld = std::clamp(2.0 + 0.6 * v, 3.0, 15.0);
    const Vec2 target = point_at(rp, arc + ld, lat_noise);
    const double alpha = wrap_angle(std::atan2(target.y - s.y, target.x - s.x) - yaw);
    const double want =
        std::clamp(std::atan(2.0 * vp.wheelbase_m * std::sin(alpha) / ld), -vp.max_steer_rad, vp.max_steer_rad);
    steer += std::clamp(want - steer, -vp.max_steer_rate * dt, vp.max_steer_rate * dt);
    const double omega = v * std::tan(steer) / vp.wheelbase_m;
    // Body attitude from the accelerations (small angles, low-passed).
    pitch += lp * (-vp.pitch_per_accel * a - pitch);
    roll += lp * (vp.roll_per_lateral_accel * v * omega - roll);

    s.t = t;
    s.yaw = wrap_angle(yaw);
    s.pitch = pitch;
    s.roll = roll;
    s.speed = v;
    s.accel = a;
    s.steer = steer;
    s.yaw_rate = omega;
    d.states.push_back(s);
    // Integrate the bicycle model over [t, t + dt).
    // Exact arc: chord 2 v sin(h) / omega = v dt sin(h) / h along the mean heading yaw + h,
    // h = omega dt / 2 (sin(h)/h by its series near 0: no cancellation for tiny yaw rates).
    const double h = 0.5 * omega * dt;
    const double chord = v * dt * (std::abs(h) < 1e-5 ? 1.0 - h * h / 6.0 : std::sin(h) / h);
    s.x += chord * std::cos(yaw + h);
    s.y += chord * std::sin(yaw + h);
    yaw += omega * dt;
    v = std::max(0.0, v + a * dt);
  }
  return d;
}

VehicleState state_at(const Drive& d, double t) {
  if (d.states.empty()) return {};
  if (t <= 0) return d.states.front();
  const double f = t / d.step_s;
  const std::size_t a = static_cast<std::size_t>(std::floor(f));
  if (a + 1 >= d.states.size()) return d.states.back();
  const double w = f - static_cast<double>(a);
  const VehicleState &p = d.states[a], &q = d.states[a + 1];
  if (w < 1e-12) return p;
  VehicleState r = p;
  r.t = t;
  r.x = p.x + w * (q.x - p.x);
  r.y = p.y + w * (q.y - p.y);
  r.z = p.z + w * (q.z - p.z);
  r.yaw = wrap_angle(p.yaw + w * wrap_angle(q.yaw - p.yaw));
  r.pitch = p.pitch + w * (q.pitch - p.pitch);
  r.roll = p.roll + w * (q.roll - p.roll);
  r.speed = p.speed + w * (q.speed - p.speed);
  return r;
}

}  // namespace dgkit::synth
