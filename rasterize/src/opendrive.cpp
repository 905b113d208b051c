// OpenDRIVE reading with pugixml: roads (planView, laneOffset, lane sections, lane widths,
// links) and junctions become RoadGraph ways, one per road side with driving lanes, joined at
// road contacts. The only translation unit that includes pugixml.
#include "dgkit/rasterize/opendrive.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>
#include <pugixml.hpp>
#include <set>
#include <unordered_map>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/georeference.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::rasterize {

using opendrive::Cubic;
using opendrive::PlanGeometry;
using opendrive::RefPoint;

bool is_driving_lane_type(std::string_view type) {
  for (const char* t : {"driving", "bidirectional", "entry", "exit", "onRamp", "offRamp", "connectingRamp",
                        "mwyEntry", "mwyExit"})
    if (type == t) return true;
  return false;
}

namespace {

constexpr double kMinSideWidth = 0.05;  // m: narrower driving lanes (tapers) make no way
constexpr double kWidthStep = 0.25;     // m: a new way where a side's width has changed this much
constexpr double kMergeM = 0.5;         // m: contact points closer than this share one node

// <type type="..."> to the OSM-like class the rest of dgkit knows; default kRoad.
RoadClass road_class(std::string_view t) {
  if (t == "motorway") return RoadClass::kMotorway;
  if (t == "townExpressway") return RoadClass::kTrunk;
  if (t == "townArterial") return RoadClass::kPrimary;
  if (t == "townCollector") return RoadClass::kSecondary;
  if (t == "rural") return RoadClass::kTertiary;
  if (t == "town" || t == "townLocal") return RoadClass::kResidential;
  if (t == "townPlayStreet" || t == "lowSpeed") return RoadClass::kLivingStreet;
  if (t == "townPrivate") return RoadClass::kService;
  return RoadClass::kRoad;
}

struct Lane {
  int id = 0;
  bool drive = false, bidirectional = false;
  std::vector<Cubic> widths, borders;  // s0 = sOffset, relative to the section start
};
struct Section {
  double s = 0.0;
  std::vector<Lane> left, right;  // by |id| ascending (from the centre lane outwards)
};
struct Link {
  bool junction = false;
  std::string id;
  int contact = -1;  // 0 start, 1 end, -1 not given
};
struct Road {
  std::string id;
  std::int64_t num_id = 0;
  bool lht = false;
  RoadClass cls = RoadClass::kRoad;
  std::vector<PlanGeometry> geoms;
  std::vector<Cubic> offsets;
  std::vector<Section> sections;
  std::optional<Link> link[2];  // predecessor (at start), successor (at end)
  double end_s = 0.0;
};
struct Connection {
  std::string incoming, connecting;
  int contact = 0;
};
struct Junction {
  std::string id;
  std::vector<Connection> connections;
};

// Errors naming the file, the line and the element.
class Reader {
 public:
  Reader(std::string file, std::string body) : file_(std::move(file)), body_(std::move(body)) {}
  const std::string& file() const { return file_; }
  const std::string& body() const { return body_; }

  [[noreturn]] void fail(pugi::xml_node n, const std::string& what) const {
    throw DataError(file_, n ? line_of_offset(body_, n.offset_debug()) : 0, what);
  }
  double number(pugi::xml_node n, const char* attr, const std::string& where,
                std::optional<double> fallback = std::nullopt) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) {
      if (fallback) return *fallback;
      fail(n, where + ": <" + n.name() + "> without " + attr);
    }
    double v = 0.0;
    if (!text::parse_double(text::trim(a.value()), v) || !std::isfinite(v))
      fail(n, where + ": <" + n.name() + "> " + attr + "=\"" + a.value() + "\": expected a finite number");
    return v;
  }
  std::string string(pugi::xml_node n, const char* attr, const std::string& where) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a || text::trim(a.value()).empty()) fail(n, where + ": <" + n.name() + "> without " + attr);
    return std::string(text::trim(a.value()));
  }
  int contact(pugi::xml_node n, const char* attr, const std::string& where, bool required) const {
    const pugi::xml_attribute a = n.attribute(attr);
    if (!a) {
      if (required) fail(n, where + ": <" + n.name() + "> without " + attr);
      return -1;
    }
    const std::string_view v = text::trim(a.value());
    if (v == "start") return 0;
    if (v == "end") return 1;
    fail(n, where + ": <" + n.name() + "> " + attr + "=\"" + a.value() + "\": expected start or end");
  }
  Cubic cubic(pugi::xml_node n, const char* s_attr, const std::string& where) const {
    return {number(n, s_attr, where), number(n, "a", where), number(n, "b", where), number(n, "c", where),
            number(n, "d", where)};
  }

 private:
  std::string file_, body_;
};

PlanGeometry read_geometry(const Reader& rd, pugi::xml_node g, const std::string& where) {
  PlanGeometry out;
  out.s = rd.number(g, "s", where);
  out.x = rd.number(g, "x", where);
  out.y = rd.number(g, "y", where);
  out.hdg = rd.number(g, "hdg", where);
  out.length = rd.number(g, "length", where);
  pugi::xml_node t = g.first_child();
  while (t && t.type() != pugi::node_element) t = t.next_sibling();
  if (!t) rd.fail(g, where + ": no line, arc, spiral, poly3 or paramPoly3 inside <geometry>");
  const std::string_view kind = t.name();
  if (kind == "line") {
    out.kind = PlanGeometry::Kind::kLine;
  } else if (kind == "arc") {
    out.kind = PlanGeometry::Kind::kArc;
    out.curvature = rd.number(t, "curvature", where);
  } else if (kind == "spiral") {
    out.kind = PlanGeometry::Kind::kSpiral;
    out.curv_start = rd.number(t, "curvStart", where);
    out.curv_end = rd.number(t, "curvEnd", where);
  } else if (kind == "poly3") {
    out.kind = PlanGeometry::Kind::kPoly3;
    const char* k[4] = {"a", "b", "c", "d"};
    for (int i = 0; i < 4; ++i) out.v[i] = rd.number(t, k[i], where);
  } else if (kind == "paramPoly3") {
    out.kind = PlanGeometry::Kind::kParamPoly3;
    const char* ku[4] = {"aU", "bU", "cU", "dU"};
    const char* kv[4] = {"aV", "bV", "cV", "dV"};
    for (int i = 0; i < 4; ++i) {
      out.u[i] = rd.number(t, ku[i], where);
      out.v[i] = rd.number(t, kv[i], where);
    }
    const pugi::xml_attribute pr = t.attribute("pRange");
    if (!pr) rd.fail(t, where + ": paramPoly3 without pRange");
    const std::string_view v = text::trim(pr.value());
    if (v != "arcLength" && v != "normalized")
      rd.fail(t, where + ": paramPoly3 pRange=\"" + pr.value() + "\": expected arcLength or normalized");
    out.normalized = v == "normalized";
  } else {
    rd.fail(t, where + ": unknown geometry <" + std::string(kind) + "> (expected line, arc, spiral, poly3 or paramPoly3)");
  }
  return out;
}

template <class T, class Key>
void sort_by(std::vector<T>& v, Key key) {
  std::stable_sort(v.begin(), v.end(), [&](const T& a, const T& b) { return key(a) < key(b); });
}

// The record in effect at s: the last one starting at or before it (the first before them all).
const Cubic* active(const std::vector<Cubic>& v, double s) {
  if (v.empty()) return nullptr;
  auto it = std::upper_bound(v.begin(), v.end(), s, [](double x, const Cubic& c) { return x < c.s0; });
  return it == v.begin() ? &v.front() : &*(it - 1);
}

Road read_road(const Reader& rd, pugi::xml_node r, std::size_t index) {
  Road road;
  road.id = rd.string(r, "id", "road #" + std::to_string(index + 1));
  const std::string where = "road " + road.id;
  if (!text::parse_int64(road.id, road.num_id)) road.num_id = 0;
  const std::string_view rule = text::trim(r.attribute("rule").value());
  if (!rule.empty() && rule != "RHT" && rule != "LHT")
    rd.fail(r, where + ": rule=\"" + std::string(rule) + "\": expected RHT or LHT");
  road.lht = rule == "LHT";
  if (const pugi::xml_node t = r.child("type")) road.cls = road_class(text::trim(t.attribute("type").value()));
  const pugi::xml_node plan = r.child("planView");
  if (!plan) rd.fail(r, where + ": no <planView>");
  int gi = 0;
  for (const pugi::xml_node g : plan.children("geometry")) {
    const std::string gw = where + ": geometry " + std::to_string(++gi);
    PlanGeometry geom = read_geometry(rd, g, gw);
    if (geom.length < 0.0) rd.fail(g, gw + ": negative length");
    if (geom.length < 1e-9) continue;  // zero-length pieces (exporters write them)
    if (const std::string e = opendrive::prepare(geom); !e.empty()) rd.fail(g, gw + ": " + e);
    road.geoms.push_back(std::move(geom));
  }
  if (road.geoms.empty()) rd.fail(plan, where + ": <planView> has no <geometry> of positive length");
  sort_by(road.geoms, [](const PlanGeometry& g) { return g.s; });
  road.end_s = road.geoms.back().s + road.geoms.back().length;

  if (const pugi::xml_node link = r.child("link")) {
    const char* names[2] = {"predecessor", "successor"};
    for (int e = 0; e < 2; ++e) {
      const pugi::xml_node l = link.child(names[e]);
      if (!l) continue;
      const std::string lw = where + ": " + names[e];
      const std::string type = rd.string(l, "elementType", lw);
      if (type != "road" && type != "junction")
        rd.fail(l, lw + ": elementType=\"" + type + "\": expected road or junction");
      road.link[e] = Link{type == "junction", rd.string(l, "elementId", lw), rd.contact(l, "contactPoint", lw, false)};
    }
  }
  const pugi::xml_node lanes = r.child("lanes");
  for (const pugi::xml_node o : lanes.children("laneOffset")) road.offsets.push_back(rd.cubic(o, "s", where + ": laneOffset"));
  sort_by(road.offsets, [](const Cubic& c) { return c.s0; });
  int si = 0;
  for (const pugi::xml_node sec : lanes.children("laneSection")) {
    const std::string sw = where + ": laneSection " + std::to_string(++si);
    Section section;
    section.s = rd.number(sec, "s", sw);
    for (const char* side : {"left", "right"}) {
      for (const pugi::xml_node l : sec.child(side).children("lane")) {
        Lane lane;
        const double id = rd.number(l, "id", sw);
        lane.id = static_cast<int>(id);
        const std::string lw = sw + ": lane " + std::to_string(lane.id);
        if (lane.id != id || lane.id == 0 || (side[0] == 'l') != (lane.id > 0))
          rd.fail(l, lw + ": expected a " + (side[0] == 'l' ? "positive" : "negative") + " integer id in <" + side + ">");
        const std::string type = rd.string(l, "type", lw);
        lane.drive = is_driving_lane_type(type);
        lane.bidirectional = type == "bidirectional";
        for (const pugi::xml_node w : l.children("width")) lane.widths.push_back(rd.cubic(w, "sOffset", lw + ": width"));
        for (const pugi::xml_node b : l.children("border")) lane.borders.push_back(rd.cubic(b, "sOffset", lw + ": border"));
        sort_by(lane.widths, [](const Cubic& c) { return c.s0; });
        sort_by(lane.borders, [](const Cubic& c) { return c.s0; });
        if (lane.drive && lane.widths.empty() && lane.borders.empty()) rd.fail(l, lw + ": driving lane without <width>");
        (side[0] == 'l' ? section.left : section.right).push_back(std::move(lane));
      }
    }
    sort_by(section.left, [](const Lane& l) { return l.id; });
    sort_by(section.right, [](const Lane& l) { return -l.id; });
    road.sections.push_back(std::move(section));
  }
  sort_by(road.sections, [](const Section& s) { return s.s; });
  return road;
}

RefPoint reference_at(const Road& r, double s) {
  auto it = std::upper_bound(r.geoms.begin(), r.geoms.end(), s, [](double x, const PlanGeometry& g) { return x < g.s; });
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
    if (const Cubic* c = active(lane.widths, ds)) w = (*c)(ds);
    else if (const Cubic* b = active(lane.borders, ds)) w = std::abs((*b)(ds)) - std::abs(t - offset);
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
                     : k > 0.0 ? std::clamp(std::sqrt(8.0 * 0.02 / k), step, 5.0)
                               : (geom.kind == PlanGeometry::Kind::kSpiral ? geom.length : step);
      if (geom.kind == PlanGeometry::Kind::kPoly3 || geom.kind == PlanGeometry::Kind::kParamPoly3) gstep = step;
      if (varying) gstep = std::min(gstep, step);
      const int n = std::max(1, static_cast<int>(std::ceil(geom.length / gstep)));
      for (int k = 0; k <= n; ++k) ss.push_back(geom.s + geom.length * k / n);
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
        p.pts.push_back(to_frame_(ref.x - std::sin(ref.hdg) * side_s.center, ref.y + std::cos(ref.hdg) * side_s.center));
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
    const RefPoint a0 = reference_at(roads_[a], roads_[a].geoms.front().s), a1 = reference_at(roads_[a], roads_[a].end_s);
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
        connectors_.push_back({x, *best, fwd && bwd ? Direction::kBoth : (fwd ? Direction::kForward : Direction::kBackward)});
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
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) throw DataError(file, 0, "no such map file");
  const Reader rd(file, read_file(path));
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_buffer(rd.body().data(), rd.body().size());
  if (!res) throw DataError(file, line_of_offset(rd.body(), res.offset), std::string("OpenDRIVE XML: ") + res.description());
  const pugi::xml_node root = doc.child("OpenDRIVE");
  if (!root) throw DataError(file, 0, "not an OpenDRIVE file (no <OpenDRIVE> root element)");

  std::vector<Road> roads;
  for (const pugi::xml_node r : root.children("road")) roads.push_back(read_road(rd, r, roads.size()));
  std::vector<Junction> junctions;
  for (const pugi::xml_node j : root.children("junction")) {
    Junction junction;
    junction.id = rd.string(j, "id", "junction #" + std::to_string(junctions.size() + 1));
    const std::string jw = "junction " + junction.id;
    for (const pugi::xml_node c : j.children("connection")) {
      const std::string cw = jw + ": connection " + std::string(c.attribute("id").value());
      junction.connections.push_back(
          {rd.string(c, "incomingRoad", cw), rd.string(c, "connectingRoad", cw), rd.contact(c, "contactPoint", cw, true)});
    }
    junctions.push_back(std::move(junction));
  }

  RoadGraph g;
  const std::string ref(text::trim(root.child("header").child("geoReference").text().get()));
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
  Builder(roads, junctions, opts, to_frame, g).run();
  g.stats.odr_roads = g.stats.ways = g.stats.highway_ways = static_cast<std::int64_t>(roads.size());
  g.stats.odr_junctions = static_cast<std::int64_t>(junctions.size());
  g.stats.nodes = static_cast<std::int64_t>(g.nodes.size());
  g.finalize();
  return g;
}

}  // namespace dgkit::rasterize
