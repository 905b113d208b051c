// OpenDRIVE roads to RoadGraph ways (the parsing is in opendrive_parse.cpp): one way per road
// side with driving lanes, joined at road contacts and junction connections.
#include "dgkit/map/opendrive.hpp"

#include "opendrive_model.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>
#include <set>
#include <unordered_map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/georeference.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::map {

using opendrive::Cubic;
using opendrive::Junction;
using opendrive::Lane;
using opendrive::PlanGeometry;
using opendrive::RefPoint;
using opendrive::Road;
using opendrive::Section;

bool is_driving_lane_type(std::string_view type) {
  for (const char* t :
       {"driving", "bidirectional", "entry", "exit", "onRamp", "offRamp", "connectingRamp", "mwyEntry", "mwyExit"})
    if (type == t) return true;
  return false;
}

namespace {

constexpr double kMinSideWidth = 0.05;  // m: narrower driving lanes (tapers) make no way
constexpr double kWidthStep = 0.25;     // m: a new way where a side's width has changed this much
constexpr double kMergeM = 0.5;         // m: contact points closer than this share one node

// The record in effect at s: the last one starting at or before it (the first before them all).
const Cubic* active(const std::vector<Cubic>& v, double s) {
  if (v.empty()) return nullptr;
  auto it = std::upper_bound(v.begin(), v.end(), s, [](double x, const Cubic& c) { return x < c.s0; });
  return it == v.begin() ? &v.front() : &*(it - 1);
}

RefPoint reference_at(const Road& r, double s) {
  auto it =
      std::upper_bound(r.geoms.begin(), r.geoms.end(), s, [](double x, const PlanGeometry& g) { return x < g.s; });
  const PlanGeometry& g = it == r.geoms.begin() ? r.geoms.front() : *(it - 1);
  return opendrive::evaluate(g, s - g.s);
}

// The driving lanes of one side at s: their total width and the lateral position (t, m, left
// positive) of the middle of their span.
struct SideSample {
  double width = 0.0, center = 0.0;
  int lanes = 0;
  bool bidirectional_only = true;
};
SideSample side_at(const Section& sec, double s, double offset, bool left) {
  SideSample out;
  double t = offset, span_in = 0.0, span_out = 0.0;
  const double ds = s - sec.s;
  for (const Lane& lane : left ? sec.left : sec.right) {
    double w = 0.0;
    if (const Cubic* c = active(lane.widths, ds))
      w = (*c)(ds);
    else if (const Cubic* b = active(lane.borders, ds))
      w = std::abs((*b)(ds)) - std::abs(t - offset);
    w = std::max(w, 0.0);
    const double t_out = left ? t + w : t - w;
    if (lane.drive && w > 0.0) {
      if (out.lanes == 0) span_in = t;
      span_out = t_out;
      out.width += w;
      ++out.lanes;
      out.bidirectional_only = out.bidirectional_only && lane.bidirectional;
    }
    t = t_out;
  }
  out.center = 0.5 * (span_in + span_out);
  return out;
}

// A run of samples of one road side with driving lanes.
struct Piece {
  std::size_t road = 0;
  Direction dir = Direction::kForward;
  std::vector<Vec2> pts;
  std::vector<double> widths;
  std::vector<int> lanes;
  bool at_start = false, at_end = false;
};

// Endpoint flows: traffic leaves the road (out) or enters it (in) at this end of the piece.
bool flows_out(Direction d, int end) {
  return d == Direction::kBoth || (end == 1 ? d == Direction::kForward : d == Direction::kBackward);
}
bool flows_in(Direction d, int end) { return flows_out(d, 1 - end) || d == Direction::kBoth; }

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::size_t{0}); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

class Builder {
 public:
  Builder(const std::vector<Road>& roads, const std::vector<Junction>& junctions, const MapOptions& opts,
          std::function<Vec2(double, double)> to_frame, RoadGraph& g)
      : roads_(roads), junctions_(junctions), opts_(opts), to_frame_(std::move(to_frame)), g_(g) {}

  void run() {
    for (std::size_t i = 0; i < roads_.size(); ++i) {
      road_index_.emplace(roads_[i].id, i);
      sample(i);
    }
    contacts();
    emit();
  }

 private:
  void sample(std::size_t ri) {
    const Road& r = roads_[ri];
    if (r.sections.empty()) return;
    std::vector<double> ss;
    const double step = opts_.opendrive_step_m > 0.0 ? opts_.opendrive_step_m : 0.5;
    // Lines with constant lanes need only their ends; curves a chord error of at most 2 cm
    // (never a step under `step` or over 5 m); poly3, paramPoly3 and varying lanes `step`.
    bool varying = false;
    for (const auto& o : r.offsets) varying = varying || o.b != 0 || o.c != 0 || o.d != 0;
    for (const auto& sec : r.sections)
      for (const auto* side : {&sec.left, &sec.right})
        for (const auto& lane : *side)
          for (const auto& w : lane.widths) varying = varying || w.b != 0 || w.c != 0 || w.d != 0;
    for (const auto& geom : r.geoms) {
      double k = 0.0;
      if (geom.kind == PlanGeometry::Kind::kArc) k = std::abs(geom.curvature);
      if (geom.kind == PlanGeometry::Kind::kSpiral) k = std::max(std::abs(geom.curv_start), std::abs(geom.curv_end));
      double gstep = geom.kind == PlanGeometry::Kind::kLine ? geom.length
                     : k > 0.0                              ? std::clamp(std::sqrt(8.0 * 0.02 / k), step, 5.0)
                               : (geom.kind == PlanGeometry::Kind::kSpiral ? geom.length : step);
      if (geom.kind == PlanGeometry::Kind::kPoly3 || geom.kind == PlanGeometry::Kind::kParamPoly3) gstep = step;
      if (varying) gstep = std::min(gstep, step);
      const int n = std::max(1, static_cast<int>(std::ceil(geom.length / gstep)));
      for (int q = 0; q <= n; ++q) ss.push_back(geom.s + geom.length * q / n);
    }
    for (const auto& sec : r.sections)
      if (sec.s > r.geoms.front().s && sec.s < r.end_s) ss.push_back(sec.s);
    std::sort(ss.begin(), ss.end());
    ss.erase(std::unique(ss.begin(), ss.end(), [](double a, double b) { return b - a < 1e-6; }), ss.end());
    const bool drive_along[2] = {r.lht, !r.lht};  // [left, right]: drives with increasing s
    for (int side = 0; side < 2; ++side) {
      const bool left = side == 0;
      const std::size_t first_piece = pieces_.size();
      bool open = false;
      for (std::size_t k = 0; k < ss.size(); ++k) {
        const double s = ss[k];
        auto sit = std::upper_bound(r.sections.begin(), r.sections.end(), s,
                                    [](double x, const Section& sec) { return x < sec.s; });
        const Section& sec = sit == r.sections.begin() ? r.sections.front() : *(sit - 1);
        const Cubic* off = active(r.offsets, s);
        const double offset = off != nullptr && s >= off->s0 ? (*off)(s) : 0.0;
        const SideSample side_s = side_at(sec, s, offset, left);
        if (side_s.width < kMinSideWidth) {
          open = false;
          continue;
        }
        if (!open) {
          Piece p;
          p.road = ri;
          p.dir = side_s.bidirectional_only ? Direction::kBoth
                                            : (drive_along[side] ? Direction::kForward : Direction::kBackward);
          p.at_start = k == 0;
          pieces_.push_back(std::move(p));
          open = true;
        }
        const RefPoint ref = reference_at(r, s);
        Piece& p = pieces_.back();
        p.pts.push_back(
            to_frame_(ref.x - std::sin(ref.hdg) * side_s.center, ref.y + std::cos(ref.hdg) * side_s.center));
        p.widths.push_back(side_s.width);
        p.lanes.push_back(side_s.lanes);
        p.at_end = k + 1 == ss.size();
      }
      // A single sample is no way.
      for (std::size_t i = pieces_.size(); i-- > first_piece;)
        if (pieces_[i].pts.size() < 2) pieces_.erase(pieces_.begin() + static_cast<std::ptrdiff_t>(i));
    }
    bool any = false;
    for (std::size_t i = 0; i < pieces_.size(); ++i) any = any || pieces_[i].road == ri;
    if (any) ++g_.stats.drivable_ways;
  }

  // Slots: piece * 2 + end (0 first sample, 1 last).
  std::vector<std::size_t> slots_at(std::size_t road, int end) const {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < pieces_.size(); ++i)
      if (pieces_[i].road == road && (end == 0 ? pieces_[i].at_start : pieces_[i].at_end)) out.push_back(2 * i + end);
    return out;
  }
  Vec2 slot_pos(std::size_t slot) const {
    const Piece& p = pieces_[slot / 2];
    return slot % 2 == 0 ? p.pts.front() : p.pts.back();
  }
  double slot_width(std::size_t slot) const {
    const Piece& p = pieces_[slot / 2];
    return slot % 2 == 0 ? p.widths.front() : p.widths.back();
  }

  // The end of road a nearer to the given end of road b (for links without contactPoint).
  int nearer_end(std::size_t a, std::size_t b, int b_end) const {
    const RefPoint pb = reference_at(roads_[b], b_end == 0 ? roads_[b].geoms.front().s : roads_[b].end_s);
    const RefPoint a0 = reference_at(roads_[a], roads_[a].geoms.front().s),
                   a1 = reference_at(roads_[a], roads_[a].end_s);
    return std::hypot(a0.x - pb.x, a0.y - pb.y) <= std::hypot(a1.x - pb.x, a1.y - pb.y) ? 0 : 1;
  }

  void contacts() {
    std::set<std::pair<std::pair<std::size_t, int>, std::pair<std::size_t, int>>> found;
    const auto add = [&](std::size_t a, int ea, std::size_t b, int eb) {
      auto x = std::make_pair(a, ea), y = std::make_pair(b, eb);
      if (y < x) std::swap(x, y);
      found.insert({x, y});
    };
    for (std::size_t i = 0; i < roads_.size(); ++i)
      for (int e = 0; e < 2; ++e) {
        const auto& l = roads_[i].link[e];
        if (!l || l->junction) continue;
        const auto it = road_index_.find(l->id);
        if (it == road_index_.end()) {
          ++g_.stats.odr_contacts_missing;
          continue;
        }
        add(i, e, it->second, l->contact >= 0 ? l->contact : nearer_end(it->second, i, e));
      }
    for (const auto& j : junctions_)
      for (const auto& c : j.connections) {
        const auto in = road_index_.find(c.incoming), conn = road_index_.find(c.connecting);
        if (in == road_index_.end() || conn == road_index_.end()) {
          ++g_.stats.odr_contacts_missing;
          continue;
        }
        // The incoming road's end that links to this junction (the nearer one if not exactly one).
        const Road& r = roads_[in->second];
        const bool l0 = r.link[0] && r.link[0]->junction && r.link[0]->id == j.id;
        const bool l1 = r.link[1] && r.link[1]->junction && r.link[1]->id == j.id;
        const int e = l0 != l1 ? (l1 ? 1 : 0) : nearer_end(in->second, conn->second, c.contact);
        add(in->second, e, conn->second, c.contact);
      }
    g_.stats.odr_contacts = static_cast<std::int64_t>(found.size());
    uf_ = UnionFind(2 * pieces_.size());
    for (const auto& [a, b] : found) {
      const auto sa = slots_at(a.first, a.second), sb = slots_at(b.first, b.second);
      for (const std::size_t x : sa) {
        const Direction dx = pieces_[x / 2].dir;
        std::optional<std::size_t> best;
        double best_d = 0.0;
        for (const std::size_t y : sb) {
          if (x == y) continue;
          const Direction dy = pieces_[y / 2].dir;
          const bool fwd = flows_out(dx, a.second) && flows_in(dy, b.second);
          const bool bwd = flows_in(dx, a.second) && flows_out(dy, b.second);
          if (!fwd && !bwd) continue;
          const Vec2 p = slot_pos(x), q = slot_pos(y);
          const double d = std::hypot(p.x - q.x, p.y - q.y);
          if (!best || d < best_d) best = y, best_d = d;
        }
        if (!best) continue;
        if (best_d <= kMergeM) {
          uf_.join(x, *best);
          continue;
        }
        const Direction dy = pieces_[*best / 2].dir;
        const bool fwd = flows_out(dx, a.second) && flows_in(dy, b.second);
        const bool bwd = flows_in(dx, a.second) && flows_out(dy, b.second);
        connectors_.push_back(
            {x, *best, fwd && bwd ? Direction::kBoth : (fwd ? Direction::kForward : Direction::kBackward)});
      }
    }
  }

  void emit() {
    // One node per merged set of endpoints, at their mean position.
    std::unordered_map<std::size_t, std::uint32_t> node_of_root;
    std::unordered_map<std::size_t, std::pair<Vec2, int>> sums;
    for (std::size_t s = 0; s < 2 * pieces_.size(); ++s) {
      auto& [sum, n] = sums[uf_.find(s)];
      const Vec2 p = slot_pos(s);
      sum.x += p.x, sum.y += p.y, ++n;
    }
    const auto endpoint = [&](std::size_t slot) {
      const std::size_t root = uf_.find(slot);
      auto it = node_of_root.find(root);
      if (it != node_of_root.end()) return it->second;
      const auto& [sum, n] = sums[root];
      const std::uint32_t id = g_.add_node({sum.x / n, sum.y / n});
      node_of_root.emplace(root, id);
      return id;
    };
    for (std::size_t pi = 0; pi < pieces_.size(); ++pi) {
      const Piece& p = pieces_[pi];
      const Road& r = roads_[p.road];
      std::vector<std::uint32_t> ids(p.pts.size());
      ids.front() = endpoint(2 * pi);
      for (std::size_t k = 1; k + 1 < p.pts.size(); ++k) ids[k] = g_.add_node(p.pts[k]);
      ids.back() = endpoint(2 * pi + 1);
      // Ways of about constant width: a new one where the width has changed by kWidthStep.
      std::size_t k0 = 0;
      for (std::size_t k = 1; k < p.pts.size(); ++k) {
        const bool last = k + 1 == p.pts.size();
        if (!last && std::abs(p.widths[k] - p.widths[k0]) < kWidthStep) continue;
        Way w;
        w.osm_id = r.num_id;
        w.cls = r.cls;
        w.direction = p.dir;
        double sum = 0.0;
        int lanes = 0;
        for (std::size_t i = k0; i <= k; ++i) {
          sum += p.widths[i];
          lanes = std::max(lanes, p.lanes[i]);
          if (w.nodes.empty() || w.nodes.back() != ids[i]) w.nodes.push_back(ids[i]);
        }
        w.width_m = sum / static_cast<double>(k - k0 + 1);
        w.lanes = lanes;
        if (w.nodes.size() >= 2) g_.add_way(std::move(w));
        k0 = k;
      }
    }
    for (const auto& c : connectors_) {
      Way w;
      const Road& r = roads_[pieces_[c.a / 2].road];
      w.osm_id = r.num_id;
      w.cls = r.cls;
      w.direction = c.dir;
      w.width_m = std::min(slot_width(c.a), slot_width(c.b));
      w.lanes = 1;
      w.nodes = {endpoint(c.a), endpoint(c.b)};
      if (w.nodes[0] != w.nodes[1]) g_.add_way(std::move(w));
    }
  }

  struct Connector {
    std::size_t a, b;
    Direction dir;
  };
  const std::vector<Road>& roads_;
  const std::vector<Junction>& junctions_;
  const MapOptions& opts_;
  std::function<Vec2(double, double)> to_frame_;
  RoadGraph& g_;
  std::unordered_map<std::string, std::size_t> road_index_;
  std::vector<Piece> pieces_;
  std::vector<Connector> connectors_;
  UnionFind uf_{0};
};

}  // namespace

RoadGraph read_opendrive(const std::filesystem::path& path, const LocalFrame& frame, const MapOptions& opts) {
  const opendrive::Document doc = opendrive::parse(path);
  const std::string file = path.string();
  RoadGraph g;
  const std::string& ref = doc.georeference;
  std::optional<GeoReference> geo;
  if (!ref.empty() && !opts.file_frame) geo.emplace(ref, file);
  g.stats.file_frame = !geo;
  std::function<Vec2(double, double)> to_frame = [](double x, double y) { return Vec2{x, y}; };
  if (geo)
    to_frame = [&](double x, double y) {
      GeoPoint ll = geo->to_wgs84(x, y);
      ll.alt = frame.origin().alt;
      const Eigen::Vector3d p = frame.forward(ll);
      return Vec2{p.x(), p.y()};
    };
  Builder(doc.roads, doc.junctions, opts, to_frame, g).run();
  g.stats.odr_roads = g.stats.ways = g.stats.highway_ways = static_cast<std::int64_t>(doc.roads.size());
  g.stats.odr_junctions = static_cast<std::int64_t>(doc.junctions.size());
  g.stats.nodes = static_cast<std::int64_t>(g.nodes.size());
  g.finalize();
  return g;
}

}  // namespace dgkit::map
