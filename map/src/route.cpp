#include <cmath>
#include <cstdio>
#include <limits>
#include <queue>

#include "dgkit/core/future.hpp"
#include "dgkit/map/route.hpp"

namespace dgkit::map {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

void push_distinct(std::vector<Vec2>& line, Vec2 p) {
  if (line.empty() || std::hypot(line.back().x - p.x, line.back().y - p.y) > 1e-6) line.push_back(p);
}

double edge_heading(const RoadGraph& g, std::uint32_t e) {
  const Vec2 a = g.nodes[g.edges[e].from], b = g.nodes[g.edges[e].to];
  return std::atan2(b.y - a.y, b.x - a.x);
}

// Follows the straightest continuation from edge e (no U-turns) until max_length is used up.
void extend_straight(const RoadGraph& g, std::uint32_t e, std::vector<Vec2>& line, double max_length) {
  double len = 0.0;
  for (std::size_t i = 1; i < line.size(); ++i) len += std::hypot(line[i].x - line[i - 1].x, line[i].y - line[i - 1].y);
  while (len < max_length) {
    const Edge& cur = g.edges[e];
    const Vec2 to = g.nodes[cur.to];
    if (!line.empty()) len += std::hypot(to.x - line.back().x, to.y - line.back().y);
    push_distinct(line, to);
    const double h = edge_heading(g, e);
    std::uint32_t best = kNone;
    double best_turn = 2.0;  // rad: sharper turns are not "straight on"
    for (const std::uint32_t n : g.out_edges[cur.to]) {
      if (g.edges[n].to == cur.from) continue;
      const double turn = std::abs(wrap(edge_heading(g, n) - h));
      if (turn < best_turn) {
        best_turn = turn;
        best = n;
      }
    }
    if (best == kNone) break;
    e = best;
  }
}

}  // namespace

std::string RouteOptions::check() const {
  char buf[128];
  if (!(horizon_s > 0.0)) {
    std::snprintf(buf, sizeof buf, "horizon_s = %g: must be > 0 s", horizon_s);
    return buf;
  }
  if (!(step_s > 0.0) || step_s > horizon_s) {
    std::snprintf(buf, sizeof buf, "step_s = %g: must be in (0, horizon_s]", step_s);
    return buf;
  }
  if (!(match_m > 0.0)) {
    std::snprintf(buf, sizeof buf, "match_m = %g: must be > 0 m", match_m);
    return buf;
  }
  if (!(max_length_m >= 0.0)) {
    std::snprintf(buf, sizeof buf, "max_length_m = %g: must be >= 0 m", max_length_m);
    return buf;
  }
  return {};
}

std::vector<Vec2> cut_polyline(std::vector<Vec2> line, double max_length) {
  double len = 0.0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double d = std::hypot(line[i].x - line[i - 1].x, line[i].y - line[i - 1].y);
    if (len + d >= max_length) {
      const double f = d > 0 ? (max_length - len) / d : 0.0;
      line[i] = {line[i - 1].x + f * (line[i].x - line[i - 1].x), line[i - 1].y + f * (line[i].y - line[i - 1].y)};
      line.resize(i + 1);
      return line;
    }
    len += d;
  }
  return line;
}

std::vector<Vec2> gt_future_route(const Sequence& seq, std::size_t i, const RouteOptions& opts, double max_length) {
  std::vector<double> times;
  for (double t = opts.step_s; t <= opts.horizon_s + 1e-9; t += opts.step_s) times.push_back(t);
  const auto fut = future_of(seq, i, times, opts.max_gap_s);
  const Frame& f = seq.frames[i];
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  std::vector<Vec2> line{{f.p.x(), f.p.y()}};
  for (const auto& p : fut) {
    if (!p.valid) break;
    push_distinct(line, {f.p.x() + c * p.x - s * p.y, f.p.y() + s * p.x + c * p.y});
  }
  return cut_polyline(std::move(line), max_length);
}

bool Router::set_goal(Vec2 goal, double goal_yaw, double match_m) {
  has_goal_ = false;
  const auto m = g_.match(goal, goal_yaw, match_m);
  if (!m) return false;
  goal_ = *m;
  has_goal_ = true;
  dist_.assign(g_.nodes.size(), std::numeric_limits<double>::infinity());
  next_.assign(g_.nodes.size(), kNone);
  using Item = std::pair<double, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  const Edge& ge = g_.edges[goal_.edge];
  dist_[ge.from] = goal_.t * ge.length;
  next_[ge.from] = goal_.edge;
  q.push({dist_[ge.from], ge.from});
  while (!q.empty()) {
    const auto [d, n] = q.top();
    q.pop();
    if (d > dist_[n]) continue;
    for (const std::uint32_t e : g_.in_edges[n]) {
      const std::uint32_t w = g_.edges[e].from;
      const double nd = d + g_.edges[e].length;
      if (nd < dist_[w]) {
        dist_[w] = nd;
        next_[w] = e;
        q.push({nd, w});
      }
    }
  }
  return true;
}

std::vector<Vec2> Router::route_from(const Pose2& p, double match_m, double max_length) const {
  if (!has_goal_) return {};
  const auto m = g_.match({p.x, p.y}, p.yaw, match_m);
  if (!m) return {};
  std::vector<Vec2> line{{p.x, p.y}, m->point};
  if (m->edge == goal_.edge && m->t <= goal_.t) {
    push_distinct(line, goal_.point);
    return cut_polyline(std::move(line), max_length);
  }
  std::uint32_t n = g_.edges[m->edge].to;
  if (!std::isfinite(dist_[n])) return {};
  double len = 0.0;
  while (true) {
    push_distinct(line, g_.nodes[n]);
    const std::uint32_t e = next_[n];
    if (e == goal_.edge) {
      push_distinct(line, goal_.point);
      break;
    }
    len += g_.edges[e].length;
    n = g_.edges[e].to;
    if (len > max_length + 1e3) break;  // the cut below decides; stop walking long routes
  }
  return cut_polyline(std::move(line), max_length);
}

std::vector<Vec2> snapped_route(const RoadGraph& g, const Sequence& seq, std::size_t i, double match_m,
                                double max_length) {
  std::vector<Vec2> line;
  std::uint32_t last_edge = kNone;
  const Frame& f0 = seq.frames[i];
  for (std::size_t j = i; j < seq.frames.size(); ++j) {
    const Frame& f = seq.frames[j];
    if (std::hypot(f.p.x() - f0.p.x(), f.p.y() - f0.p.y()) > max_length) break;
    const auto m = g.match({f.p.x(), f.p.y()}, f.yaw, match_m);
    if (!m) continue;
    if (last_edge != kNone && m->edge != last_edge) {
      const Edge& a = g.edges[last_edge];
      if (a.to == g.edges[m->edge].from) push_distinct(line, g.nodes[a.to]);
    }
    push_distinct(line, m->point);
    last_edge = m->edge;
  }
  if (last_edge == kNone) return {};
  extend_straight(g, last_edge, line, max_length);
  return cut_polyline(std::move(line), max_length);
}

std::vector<Vec2> shortest_path(const RoadGraph& g, Vec2 from, Vec2 to, double match_m) {
  Router r(g);
  if (!r.set_goal(to, -100.0, match_m)) return {};
  const auto m = g.match(from, -100.0, match_m);
  if (!m) return {};
  // Try the matched edge's heading first, then the opposite one.
  const double h = edge_heading(g, m->edge);
  auto line = r.route_from({from.x, from.y, h}, match_m, std::numeric_limits<double>::infinity());
  if (line.empty()) line = r.route_from({from.x, from.y, h + M_PI}, match_m, std::numeric_limits<double>::infinity());
  return line;
}

Sequence synthetic_drive(const std::vector<Vec2>& path, double speed, double rate_hz, const LocalFrame& frame,
                         const std::string& name) {
  Sequence seq;
  seq.info.name = name;
  seq.info.env = "synthetic";
  seq.info.source = "dgraster synth-drive";
  const double step = speed / rate_hz;
  std::size_t seg = 0;
  double along = 0.0;  // distance into segment seg
  for (std::int64_t k = 0; seg + 1 < path.size(); ++k) {
    const Vec2 a = path[seg], b = path[seg + 1];
    const double l = std::hypot(b.x - a.x, b.y - a.y);
    if (l < 1e-9 || along > l) {
      along -= l;
      ++seg;
      --k;
      continue;
    }
    const double yaw = std::atan2(b.y - a.y, b.x - a.x);
    Frame f;
    f.index = k;
    f.t_ns =
        1'600'000'000'000'000'000LL + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
    f.p = {a.x + along / l * (b.x - a.x), a.y + along / l * (b.y - a.y), 0.0};
    f.yaw = yaw;
    f.v = {speed * std::cos(yaw), speed * std::sin(yaw), 0.0};
    f.speed = speed;
    f.geo = frame.reverse(f.p);
    char img[160];
    std::snprintf(img, sizeof img, "images/%s/%06lld.png", name.c_str(), static_cast<long long>(k));
    f.image = img;
    seq.frames.push_back(f);
    along += step;
  }
  seq.info.frames = static_cast<std::int64_t>(seq.frames.size());
  return seq;
}

}  // namespace dgkit::map
