// OpenDRIVE reader: reference-line geometry against closed forms, lanes (widths, offsets, types,
// sections, driving side), links across a junction, the geoReference through PROJ, CARLA's
// Town01 along a leaderboard route, and malformed files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "dgkit/convert/carla.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/georeference.hpp"
#include "dgkit/map/opendrive.hpp"
#include "dgkit/map/route.hpp"

namespace fs = std::filesystem;
using namespace dgkit;
using namespace dgkit::map;
using opendrive::PlanGeometry;

namespace {

const fs::path kFixtures = fs::path(DGKIT_SOURCE_DIR) / "tests" / "fixtures" / "opendrive";
const fs::path kTown01 = fs::path(DGKIT_SOURCE_DIR) / "tests" / "fixtures" / "carla" / "Town01.xodr";
const LocalFrame kCarlaFrame(FrameKind::kEnuWgs84, {49.0, 8.0, 0.0});

// Fresnel integrals C(z) = int_0^z cos(pi t^2 / 2) dt and S(z) by their power series
// (converge everywhere; accurate to ~1e-15 for |z| <= 2).
void fresnel(double z, double& c, double& s) {
  c = s = 0.0;
  const double h = std::numbers::pi / 2;
  double term = z;  // (-1)^n (pi/2)^(2n) z^(4n+1) / (2n)!  (for C; S uses the odd powers)
  for (int n = 0; n < 40; ++n) {
    c += term / (4 * n + 1);
    const double ts = term * h * z * z / (2 * n + 1);
    s += ts / (4 * n + 3);
    term = -ts * h * z * z / (2 * n + 2);
  }
}

// End point of a spiral from the origin, heading 0, curvature k0 -> k1 over L (closed form in
// Fresnel integrals).
Vec2 spiral_end(double k0, double k1, double L) {
  double c = (k1 - k0) / L;
  const double mirror = c < 0 ? -1.0 : 1.0;
  if (c < 0) k0 = -k0, c = -c;
  const double a = std::sqrt(std::numbers::pi / c), phi = k0 * k0 / (2 * c);
  double c0, s0, c1, s1;
  fresnel(k0 / c / a, c0, s0);
  fresnel((L + k0 / c) / a, c1, s1);
  const double dc = c1 - c0, ds = s1 - s0;
  return {a * (std::cos(phi) * dc + std::sin(phi) * ds), mirror * a * (std::cos(phi) * ds - std::sin(phi) * dc)};
}

PlanGeometry geometry(PlanGeometry::Kind kind, double x, double y, double hdg, double length) {
  PlanGeometry g;
  g.kind = kind, g.x = x, g.y = y, g.hdg = hdg, g.length = length;
  return g;
}

double parabola_length(double c, double X) {  // arc length of v = c u^2 over [0, X]
  return 0.5 * (X * std::sqrt(1 + 4 * c * c * X * X) + std::asinh(2 * c * X) / (2 * c));
}

std::string message_of(const fs::path& f) {
  try {
    (void)read_opendrive(f, kCarlaFrame);
  } catch (const DataError& e) {
    return std::string(e.what()) + " @" + std::to_string(e.line());
  }
  return "no error";
}

fs::path write_temp(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / "dgkit_test_opendrive";
  fs::create_directories(dir);
  write_file_atomic(dir / name, body);
  return dir / name;
}

const char* kRoadTemplate = R"(<?xml version="1.0"?>
<OpenDRIVE>
  <header revMajor="1" revMinor="6"/>
  <road id="5" length="10" junction="-1">
    <planView>
      GEOMETRY
    </planView>
    <lanes><laneSection s="0">
      <right><lane id="-1" type="driving">WIDTH</lane></right>
    </laneSection></lanes>
  </road>
</OpenDRIVE>
)";

std::string road_with(const std::string& geometry,
                      const std::string& width = R"(<width sOffset="0" a="3" b="0" c="0" d="0"/>)") {
  std::string s = kRoadTemplate;
  s.replace(s.find("GEOMETRY"), 8, geometry);
  s.replace(s.find("WIDTH"), 5, width);
  return s;
}

}  // namespace

TEST(OpenDriveGeometry, FresnelSeriesMatchesKnownValues) {
  double c, s;
  fresnel(1.0, c, s);
  EXPECT_NEAR(c, 0.7798934003768228, 1e-14);
  EXPECT_NEAR(s, 0.4382591473903548, 1e-14);
}

TEST(OpenDriveGeometry, LineEnd) {
  const auto g = geometry(PlanGeometry::Kind::kLine, 1, 2, 0.3, 10);
  const auto p = opendrive::evaluate(g, 10);
  EXPECT_NEAR(p.x, 1 + 10 * std::cos(0.3), 1e-12);
  EXPECT_NEAR(p.y, 2 + 10 * std::sin(0.3), 1e-12);
  EXPECT_NEAR(p.hdg, 0.3, 1e-15);
}

TEST(OpenDriveGeometry, ArcCentreEndAndHeading) {
  for (const double k : {0.05, -0.05}) {
    auto g = geometry(PlanGeometry::Kind::kArc, 1, 2, 0.3, 30);
    g.curvature = k;
    const double R = 1 / k;
    const Vec2 centre{1 - R * std::sin(0.3), 2 + R * std::cos(0.3)};
    for (const double s : {0.0, 7.5, 30.0}) {
      const auto p = opendrive::evaluate(g, s);
      EXPECT_NEAR(std::hypot(p.x - centre.x, p.y - centre.y), std::abs(R), 1e-9) << k << " " << s;
      EXPECT_NEAR(p.hdg, 0.3 + k * s, 1e-12);
    }
    const auto e = opendrive::evaluate(g, 30);
    EXPECT_NEAR(e.x, centre.x + R * std::sin(0.3 + k * 30), 1e-9);
    EXPECT_NEAR(e.y, centre.y - R * std::cos(0.3 + k * 30), 1e-9);
  }
}

TEST(OpenDriveGeometry, SpiralEndMatchesFresnelClosedForm) {
  struct Case {
    double k0, k1, L;
  };
  for (const Case c :
       {Case{0.0, 0.1, 20.0}, Case{0.02, -0.04, 30.0}, Case{-0.01, 0.08, 45.0}, Case{0.05, 0.05 + 1e-3, 10.0}}) {
    auto g = geometry(PlanGeometry::Kind::kSpiral, 0, 0, 0, c.L);
    g.curv_start = c.k0, g.curv_end = c.k1;
    const auto p = opendrive::evaluate(g, c.L);
    const Vec2 ref = spiral_end(c.k0, c.k1, c.L);
    EXPECT_NEAR(p.x, ref.x, 1e-6) << c.k0 << " -> " << c.k1;
    EXPECT_NEAR(p.y, ref.y, 1e-6) << c.k0 << " -> " << c.k1;
    EXPECT_NEAR(p.hdg, 0.5 * (c.k0 + c.k1) * c.L, 1e-12);
  }
  // Placed: the local end rotated by hdg and shifted.
  auto g = geometry(PlanGeometry::Kind::kSpiral, 5, -3, 1.0, 20);
  g.curv_start = 0.0, g.curv_end = 0.1;
  const Vec2 l = spiral_end(0.0, 0.1, 20);
  const auto p = opendrive::evaluate(g, 20);
  EXPECT_NEAR(p.x, 5 + std::cos(1.0) * l.x - std::sin(1.0) * l.y, 1e-6);
  EXPECT_NEAR(p.y, -3 + std::sin(1.0) * l.x + std::cos(1.0) * l.y, 1e-6);
  EXPECT_NEAR(p.hdg, 1.0 + 1.0, 1e-12);  // heading change c L^2 / 2 = 1 rad
}

TEST(OpenDriveGeometry, Poly3AndParamPoly3FollowTheParabolaByArcLength) {
  // v = 0.02 u^2 up to u = 20 (v = 8), written as poly3 and as paramPoly3 with both pRanges.
  const double c = 0.02, X = 20.0, L = parabola_length(c, X), Lh = parabola_length(c, 10.0);
  std::vector<PlanGeometry> gs;
  auto p3 = geometry(PlanGeometry::Kind::kPoly3, 3, 4, 0.5, L);
  p3.v[2] = c;
  gs.push_back(p3);
  auto pn = geometry(PlanGeometry::Kind::kParamPoly3, 3, 4, 0.5, L);
  pn.u[1] = X, pn.v[2] = c * X * X, pn.normalized = true;
  gs.push_back(pn);
  auto pa = geometry(PlanGeometry::Kind::kParamPoly3, 3, 4, 0.5, L);
  pa.u[1] = X / L, pa.v[2] = c * X * X / (L * L), pa.normalized = false;
  gs.push_back(pa);
  const auto place = [](double u, double v) {
    return Vec2{3 + std::cos(0.5) * u - std::sin(0.5) * v, 4 + std::sin(0.5) * u + std::cos(0.5) * v};
  };
  for (auto& g : gs) {
    ASSERT_EQ(opendrive::prepare(g), "");
    const auto e = opendrive::evaluate(g, L);
    const Vec2 want = place(X, c * X * X);
    EXPECT_NEAR(e.x, want.x, 1e-6) << static_cast<int>(g.kind) << " normalized " << g.normalized;
    EXPECT_NEAR(e.y, want.y, 1e-6);
    EXPECT_NEAR(e.hdg, 0.5 + std::atan(2 * c * X), 1e-9);
    const auto m = opendrive::evaluate(g, Lh);  // arc length to u = 10
    const Vec2 wm = place(10.0, c * 100.0);
    EXPECT_NEAR(m.x, wm.x, 1e-6);
    EXPECT_NEAR(m.y, wm.y, 1e-6);
  }
}

TEST(OpenDrive, LaneWidthsOffsetsTypesAndDirections) {
  const RoadGraph g = read_opendrive(kFixtures / "lanes.xodr", kCarlaFrame);
  EXPECT_TRUE(g.stats.file_frame);
  EXPECT_EQ(g.stats.odr_roads, 2);
  EXPECT_EQ(g.stats.drivable_ways, 2);
  int right = 0, left = 0, lht_fwd = 0, lht_bwd = 0;
  for (const auto& w : g.ways) {
    ASSERT_GE(w.nodes.size(), 2u);
    const Vec2 a = g.nodes[w.nodes.front()], b = g.nodes[w.nodes.back()];
    if (w.osm_id == 1 && w.direction == Direction::kForward) {
      ++right;
      EXPECT_LT(a.x, b.x);  // along the reference line
      for (const auto n : w.nodes) {
        const Vec2 p = g.nodes[n];
        // s < 60: lanes -1 (3.5) and -2 (3 + 0.01 s) right of the 0.5 m offset; s >= 60: -1 only.
        if (p.x < 60.0 - 1e-9) {
          EXPECT_NEAR(p.y, -2.75 - 0.005 * p.x, 1e-9) << p.x;
        } else {
          EXPECT_NEAR(p.y, -1.25, 1e-9) << p.x;
        }
      }
      const double xm = 0.5 * (a.x + b.x);
      if (b.x <= 60.0 - 1e-9 || (a.x < 59 && w.nodes.size() > 2 && b.x < 60.5)) {
        EXPECT_NEAR(w.width_m, 6.5 + 0.01 * std::min(xm, 59.5), 0.26) << xm;
        EXPECT_EQ(w.lanes, 2);
      } else if (a.x >= 60.0 - 1e-9) {
        EXPECT_NEAR(w.width_m, 3.5, 1e-9);
        EXPECT_EQ(w.lanes, 1);
      }
    } else if (w.osm_id == 1) {
      ++left;
      EXPECT_EQ(w.direction, Direction::kBackward);
      EXPECT_NEAR(w.width_m, 3.0, 1e-9);  // the sidewalk (lane 2) is not road surface
      for (const auto n : w.nodes) {
        EXPECT_NEAR(g.nodes[n].y, 2.0, 1e-9);
        EXPECT_LT(g.nodes[n].x, 60.0 - 1e-9);  // lane 1 is type none from s = 60
      }
    } else {
      ASSERT_EQ(w.osm_id, 2);
      // Left-hand traffic: the left lane (x = -1.5 for a road heading north) drives along s.
      if (w.direction == Direction::kForward) {
        ++lht_fwd;
        EXPECT_NEAR(a.x, -1.5, 1e-9);
        EXPECT_LT(a.y, b.y);
      } else {
        ++lht_bwd;
        EXPECT_EQ(w.direction, Direction::kBackward);
        EXPECT_NEAR(a.x, 1.5, 1e-9);
      }
    }
  }
  EXPECT_GE(right, 3);  // width 6.5 -> 7.1 over 60 m splits into pieces, then 3.5
  EXPECT_EQ(left, 1);
  EXPECT_EQ(lht_fwd, 1);
  EXPECT_EQ(lht_bwd, 1);
  EXPECT_FALSE(describe(g.stats).empty());
}

TEST(OpenDrive, LaneTypes) {
  EXPECT_TRUE(is_driving_lane_type("driving"));
  EXPECT_TRUE(is_driving_lane_type("onRamp"));
  EXPECT_TRUE(is_driving_lane_type("bidirectional"));
  for (const char* t : {"sidewalk", "border", "shoulder", "parking", "none", "median", "biking", "curb"})
    EXPECT_FALSE(is_driving_lane_type(t)) << t;
}

TEST(OpenDrive, LinksAndJunctionsConnectRoadsForTheRouter) {
  const RoadGraph g = read_map(kFixtures / "junction.xodr", kCarlaFrame);
  EXPECT_FALSE(g.stats.file_frame);
  EXPECT_EQ(g.stats.odr_roads, 5);
  EXPECT_EQ(g.stats.odr_junctions, 1);
  EXPECT_EQ(g.stats.odr_contacts, 4);
  EXPECT_EQ(g.stats.odr_contacts_missing, 0);
  Router router(g);
  // Road 1 eastbound -> left turn -> road 3 northbound.
  ASSERT_TRUE(router.set_goal({111.75, 80.0}, std::numbers::pi / 2, 5.0));
  const auto turn = router.route_from({50.0, -1.75, 0.0}, 5.0, 1000.0);
  ASSERT_GE(turn.size(), 2u);
  bool on_arc = false;  // the right lane of the turn: radius 11.75 about (100, 10)
  for (const auto& p : turn)
    if (p.x > 102 && p.y < 8) on_arc = on_arc || std::abs(std::hypot(p.x - 100, p.y - 10) - 11.75) < 0.05;
  EXPECT_TRUE(on_arc);
  EXPECT_NEAR(turn.back().x, 111.75, 0.01);
  // Road 1 eastbound -> straight on -> road 2.
  ASSERT_TRUE(router.set_goal({170.0, -1.75}, 0.0, 5.0));
  EXPECT_GE(router.route_from({50.0, -1.75, 0.0}, 5.0, 1000.0).size(), 2u);
  // Road 3 southbound -> right turn back onto road 1 westbound.
  ASSERT_TRUE(router.set_goal({50.0, 1.75}, std::numbers::pi, 5.0));
  EXPECT_GE(router.route_from({108.25, 80.0, -std::numbers::pi / 2}, 5.0, 1000.0).size(), 2u);
  // Road 2 eastbound leads nowhere (no link at its end).
  EXPECT_TRUE(router.route_from({170.0, -1.75, 0.0}, 5.0, 1000.0).empty());
}

TEST(OpenDrive, GeoReferenceThroughProj) {
  // CARLA's tmerc at 49 N 8 E: the origin is (49, 8) and the ENU frame there matches the
  // file's x/y to well under a millimetre across a town.
  const GeoReference geo("+proj=tmerc +lat_0=49 +lon_0=8 +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs");
  const GeoPoint o = geo.to_wgs84(0, 0);
  EXPECT_NEAR(o.lat, 49.0, 1e-12);
  EXPECT_NEAR(o.lon, 8.0, 1e-12);
  for (const Vec2 p : {Vec2{400, -350}, Vec2{-1000, 1000}}) {
    const Eigen::Vector3d q = kCarlaFrame.forward(geo.to_wgs84(p.x, p.y));
    EXPECT_NEAR(q.x(), p.x, 1e-3);
    EXPECT_NEAR(q.y(), p.y, 1e-3);
  }
  // Town01's string has no +proj and no ellipsoid: CARLA's tmerc on WGS84.
  const GeoReference town("+lat_0=4.9000000000000000e+1 +lon_0=8.0000000000000000e+0");
  const GeoPoint a = town.to_wgs84(300, -200), b = geo.to_wgs84(300, -200);
  EXPECT_NEAR(a.lat, b.lat, 1e-12);
  EXPECT_NEAR(a.lon, b.lon, 1e-12);
  // convert's reader gives the same origin as before (tests/unit/test_carla.cpp).
  const GeoPoint c = convert::read_xodr_georeference(kTown01);
  EXPECT_NEAR(c.lat, 49.0, 1e-12);
  EXPECT_NEAR(c.lon, 8.0, 1e-12);
  EXPECT_THROW(GeoReference("+proj=nonsense +lat_0=1", "x.xodr"), DataError);
  // A frame elsewhere: the graph is placed through lat/lon (the ENU axes 100 m east turn by
  // the meridian convergence, 2e-5 rad: millimetres here).
  const LocalFrame shifted(FrameKind::kEnuWgs84, geo.to_wgs84(100.0, 0.0));
  const RoadGraph g = read_opendrive(kFixtures / "junction.xodr", shifted);
  const RoadGraph h = read_opendrive(kFixtures / "junction.xodr", kCarlaFrame);
  ASSERT_EQ(g.nodes.size(), h.nodes.size());
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    EXPECT_NEAR(g.nodes[i].x, h.nodes[i].x - 100.0, 1e-2);
    EXPECT_NEAR(g.nodes[i].y, h.nodes[i].y, 1e-2);
  }
  // file_frame keeps the file's own x/y even with a geoReference.
  MapOptions ff;
  ff.file_frame = true;
  const RoadGraph f = read_opendrive(kFixtures / "junction.xodr", shifted, ff);
  EXPECT_TRUE(f.stats.file_frame);
  EXPECT_NEAR(f.nodes[0].x, h.nodes[0].x, 1e-3);
}

TEST(OpenDrive, Town01ParsesAndCarriesTheLeaderboardRoute) {
  const RoadGraph g = read_map(kTown01, kCarlaFrame);
  EXPECT_EQ(g.stats.odr_roads, 98);
  EXPECT_EQ(g.stats.odr_junctions, 12);
  EXPECT_EQ(g.stats.drivable_ways, 98);
  EXPECT_EQ(g.stats.odr_contacts_missing, 0);
  EXPECT_GT(g.stats.odr_contacts, 150);
  EXPECT_FALSE(g.stats.file_frame);
  // Leaderboard 1.0 devtest route 0 (Town01), CARLA x, y (left-handed: file y = -CARLA y) and
  // yaw (deg, clockwise), from ../shared/data/carla/leaderboard1.0_routes_devtest.xml.
  struct Wp {
    double x, y, yaw;
  };
  const Wp route[] = {{338.7027893066406, 226.75003051757812, 269.9790954589844},
                      {321.98931884765625, 194.67242431640625, 179.83230590820312},
                      {283.6903991699219, 194.78451538085938, 179.83230590820312},
                      {108.0505142211914, 195.29856872558594, 179.83230590820312},
                      {88.40200805664062, 210.57827758789062, 89.99128723144531},
                      {88.41706848144531, 309.6344299316406, 89.99128723144531},
                      {75.58748626708984, 326.3004455566406, 180.0352020263672},
                      {14.334035873413086, 326.2628173828125, 180.0352020263672},
                      {1.8717632293701172, 299.4347229003906, 269.8846435546875},
                      {1.612621784210205, 170.71238708496094, 269.8846435546875},
                      {1.3654530048370361, 47.93744659423828, 269.8846435546875}};
  Router router(g);
  for (std::size_t i = 0; i < std::size(route); ++i) {
    const Vec2 p{route[i].x, -route[i].y};
    const double yaw = -route[i].yaw * std::numbers::pi / 180.0;
    // On a driving lane's centre, in its direction (the waypoints lie within 0.6 m of one).
    const auto m = g.match(p, yaw, 5.0, 0.3);
    ASSERT_TRUE(m) << "waypoint " << i;
    EXPECT_LT(m->distance, 1.0) << "waypoint " << i;
    if (i == 0) continue;
    // The graph route from the previous waypoint reaches this one.
    ASSERT_TRUE(router.set_goal(p, yaw, 5.0)) << i;
    const Vec2 q{route[i - 1].x, -route[i - 1].y};
    const auto path = router.route_from({q.x, q.y, -route[i - 1].yaw * std::numbers::pi / 180.0}, 5.0, 5000.0);
    ASSERT_GE(path.size(), 2u) << "no route from waypoint " << i - 1 << " to " << i;
    EXPECT_LT(std::hypot(path.back().x - p.x, path.back().y - p.y), 1.0) << i;
  }
}

TEST(OpenDrive, MalformedFilesNameTheElement) {
  const std::string broken = message_of(kFixtures / "broken_paramPoly3.xodr");
  EXPECT_NE(broken.find("road 7: geometry 2: paramPoly3 without pRange"), std::string::npos) << broken;
  EXPECT_NE(broken.find("@9"), std::string::npos) << broken;
  const auto msg = [](const std::string& name, const std::string& body) { return message_of(write_temp(name, body)); };
  const std::string line = R"(<geometry s="0" x="0" y="0" hdg="HDG" length="10"><line/></geometry>)";
  EXPECT_EQ(msg("ok.xodr", road_with(std::string(line).replace(line.find("HDG"), 3, "0"))), "no error");
  std::string m = msg("num.xodr", road_with(std::string(line).replace(line.find("HDG"), 3, "abc")));
  EXPECT_NE(m.find("road 5: geometry 1: <geometry> hdg=\"abc\": expected a finite number"), std::string::npos) << m;
  EXPECT_NE(m.find("@6"), std::string::npos) << m;
  m = msg("nan.xodr", road_with(std::string(line).replace(line.find("HDG"), 3, "nan")));
  EXPECT_NE(m.find("expected a finite number"), std::string::npos) << m;
  m = msg("missing.xodr", road_with(R"(<geometry s="0" x="0" y="0" hdg="0"><line/></geometry>)"));
  EXPECT_NE(m.find("road 5: geometry 1: <geometry> without length"), std::string::npos) << m;
  m = msg("unknown.xodr", road_with(R"(<geometry s="0" x="0" y="0" hdg="0" length="5"><clothoid/></geometry>)"));
  EXPECT_NE(m.find("road 5: geometry 1: unknown geometry <clothoid>"), std::string::npos) << m;
  m = msg("empty.xodr", road_with(R"(<geometry s="0" x="0" y="0" hdg="0" length="5"/>)"));
  EXPECT_NE(m.find("no line, arc, spiral, poly3 or paramPoly3"), std::string::npos) << m;
  m = msg("arc.xodr", road_with(R"(<geometry s="0" x="0" y="0" hdg="0" length="5"><arc/></geometry>)"));
  EXPECT_NE(m.find("<arc> without curvature"), std::string::npos) << m;
  m = msg(
      "prange.xodr",
      road_with(
          R"(<geometry s="0" x="0" y="0" hdg="0" length="5"><paramPoly3 aU="0" bU="1" cU="0" dU="0" aV="0" bV="0" cV="0" dV="0" pRange="metres"/></geometry>)"));
  EXPECT_NE(m.find("pRange=\"metres\": expected arcLength or normalized"), std::string::npos) << m;
  m = msg("width.xodr",
          road_with(std::string(line).replace(line.find("HDG"), 3, "0"), R"(<width sOffset="0" a="3" b="0" c="0"/>)"));
  EXPECT_NE(m.find("road 5: laneSection 1: lane -1: width: <width> without d"), std::string::npos) << m;
  m = msg("nowidth.xodr", road_with(std::string(line).replace(line.find("HDG"), 3, "0"), ""));
  EXPECT_NE(m.find("lane -1: driving lane without <width>"), std::string::npos) << m;
  m = msg("noplan.xodr", R"(<OpenDRIVE><road id="3" length="1"/></OpenDRIVE>)");
  EXPECT_NE(m.find("road 3: no <planView>"), std::string::npos) << m;
  m = msg("xml.xodr", "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n  <road id=\"1\"\n");
  EXPECT_NE(m.find("OpenDRIVE XML:"), std::string::npos) << m;
  m = msg("root.xodr", "<osm/>");
  EXPECT_NE(m.find("not an OpenDRIVE file"), std::string::npos) << m;
  m = msg("georef.xodr", R"(<OpenDRIVE><header><geoReference>+proj=nonsense</geoReference></header></OpenDRIVE>)");
  EXPECT_NE(m.find("<geoReference>"), std::string::npos) << m;
  m = msg("link.xodr",
          road_with(std::string(line).replace(line.find("HDG"), 3, "0"))
              .replace(road_with("").find("<planView>"), 0,
                       R"(<link><successor elementType="road" elementId="9" contactPoint="middle"/></link>)"));
  EXPECT_NE(m.find("road 5: successor: <successor> contactPoint=\"middle\": expected start or end"), std::string::npos)
      << m;
  EXPECT_NE(message_of(kFixtures / "nonexistent.xodr").find("no such map file"), std::string::npos);
}
