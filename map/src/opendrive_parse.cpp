// OpenDRIVE parsing with pugixml (the only translation unit that includes it): roads
// (planView geometries, laneOffset, lane sections, lane widths and types, links) and junction
// connections, checked as they are read.
#include <algorithm>
#include <cmath>
#include <pugixml.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/georeference.hpp"
#include "dgkit/core/text.hpp"
#include "opendrive_model.hpp"

namespace dgkit::map::opendrive {

namespace {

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
    rd.fail(t,
            where + ": unknown geometry <" + std::string(kind) + "> (expected line, arc, spiral, poly3 or paramPoly3)");
  }
  return out;
}

template <class T, class Key>
void sort_by(std::vector<T>& v, Key key) {
  std::stable_sort(v.begin(), v.end(), [&](const T& a, const T& b) { return key(a) < key(b); });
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
  for (const pugi::xml_node o : lanes.children("laneOffset"))
    road.offsets.push_back(rd.cubic(o, "s", where + ": laneOffset"));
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
          rd.fail(l,
                  lw + ": expected a " + (side[0] == 'l' ? "positive" : "negative") + " integer id in <" + side + ">");
        const std::string type = rd.string(l, "type", lw);
        lane.drive = is_driving_lane_type(type);
        lane.bidirectional = type == "bidirectional";
        for (const pugi::xml_node w : l.children("width"))
          lane.widths.push_back(rd.cubic(w, "sOffset", lw + ": width"));
        for (const pugi::xml_node b : l.children("border"))
          lane.borders.push_back(rd.cubic(b, "sOffset", lw + ": border"));
        sort_by(lane.widths, [](const Cubic& c) { return c.s0; });
        sort_by(lane.borders, [](const Cubic& c) { return c.s0; });
        if (lane.drive && lane.widths.empty() && lane.borders.empty())
          rd.fail(l, lw + ": driving lane without <width>");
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

}  // namespace

Document parse(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) throw DataError(file, 0, "no such map file");
  const Reader rd(file, read_file(path));
  pugi::xml_document doc;
  const pugi::xml_parse_result res = doc.load_buffer(rd.body().data(), rd.body().size());
  if (!res)
    throw DataError(file, line_of_offset(rd.body(), res.offset), std::string("OpenDRIVE XML: ") + res.description());
  const pugi::xml_node root = doc.child("OpenDRIVE");
  if (!root) throw DataError(file, 0, "not an OpenDRIVE file (no <OpenDRIVE> root element)");

  Document doc_out;
  std::vector<Road>& roads = doc_out.roads;
  for (const pugi::xml_node r : root.children("road")) roads.push_back(read_road(rd, r, roads.size()));
  std::vector<Junction>& junctions = doc_out.junctions;
  for (const pugi::xml_node j : root.children("junction")) {
    Junction junction;
    junction.id = rd.string(j, "id", "junction #" + std::to_string(junctions.size() + 1));
    const std::string jw = "junction " + junction.id;
    for (const pugi::xml_node c : j.children("connection")) {
      const std::string cw = jw + ": connection " + std::string(c.attribute("id").value());
      junction.connections.push_back({rd.string(c, "incomingRoad", cw), rd.string(c, "connectingRoad", cw),
                                      rd.contact(c, "contactPoint", cw, true)});
    }
    junctions.push_back(std::move(junction));
  }

  doc_out.georeference = std::string(text::trim(root.child("header").child("geoReference").text().get()));
  return doc_out;
}

}  // namespace dgkit::map::opendrive
