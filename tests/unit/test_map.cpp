// dgkit::map — OSM reading, road graph, projection, route sources.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "dgkit/core/error.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/map/route.hpp"

namespace dgkit::map {
namespace {

const std::string kFixtures = std::string(DGKIT_SOURCE_DIR) + "/tests/fixtures/osm/";
const std::string kOxford = std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2";
const LocalFrame kFrame(FrameKind::kEnuWgs84, {51.7600, -1.2620, 0.0});

std::size_t count_edges(const RoadGraph& g, std::int64_t a, std::int64_t b) {
  std::size_t n = 0;
  for (const auto& e : g.edges)
    if (g.node_ids[e.from] == a && g.node_ids[e.to] == b) ++n;
  return n;
}

TEST(RasterMap, SmallFileEdgesAndOneway) {
  const RoadGraph g = read_osm(kFixtures + "small.osm", kFrame);
  EXPECT_EQ(g.stats.nodes, 11);
  EXPECT_EQ(g.stats.ways, 8);
  EXPECT_EQ(g.stats.highway_ways, 7);
  EXPECT_EQ(g.stats.drivable_ways, 6);
  EXPECT_EQ(g.ways.size(), 6u);
  EXPECT_EQ(g.nodes.size(), 10u);
  EXPECT_EQ(g.edges.size(), 14u);
  EXPECT_EQ(g.stats.nodes_outside_bounds, 1);
  EXPECT_EQ(g.stats.relation_members, 2);
  EXPECT_EQ(g.stats.relation_members_missing, 1);
  // two-way primary
  EXPECT_EQ(count_edges(g, 1, 2), 1u);
  EXPECT_EQ(count_edges(g, 2, 1), 1u);
  // oneway=yes, oneway=-1
  EXPECT_EQ(count_edges(g, 3, 4), 1u);
  EXPECT_EQ(count_edges(g, 4, 3), 0u);
  EXPECT_EQ(count_edges(g, 5, 4), 1u);
  EXPECT_EQ(count_edges(g, 4, 5), 0u);
  // roundabout: way order only; motorway_link implied oneway; roundabout + oneway=no both ways
  EXPECT_EQ(count_edges(g, 5, 6), 1u);
  EXPECT_EQ(count_edges(g, 6, 5), 0u);
  EXPECT_EQ(count_edges(g, 7, 5), 1u);
  EXPECT_EQ(count_edges(g, 2, 8), 1u);
  EXPECT_EQ(count_edges(g, 8, 2), 0u);
  EXPECT_EQ(count_edges(g, 9, 8), 1u);
  // widths: lanes=2 -> 6.5 m, width=5.5, service default 4
  for (const auto& w : g.ways) {
    if (w.osm_id == 100) {
      EXPECT_DOUBLE_EQ(w.width_m, 2 * kLaneWidth);
    }
    if (w.osm_id == 101) {
      EXPECT_DOUBLE_EQ(w.width_m, 5.5);
    }
    if (w.osm_id == 102) {
      EXPECT_DOUBLE_EQ(w.width_m, default_width(RoadClass::kService));
    }
  }
}

// Relation members are counted missing when the file has no such object anywhere, whatever
// the order of the file: here a relation comes first, members name objects listed after them,
// a repeated member counts each time, and one of each type is absent (counted by hand: 4).
TEST(RasterMap, RelationMembersMissingInAFileNotSortedByType) {
  const auto file = std::filesystem::temp_directory_path() / "dgkit-test-unsorted-members.osm";
  std::ofstream(file) << R"(<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6" generator="hand">
  <relation id="7"><member type="node" ref="2" role=""/><member type="node" ref="9" role=""/>
    <member type="way" ref="50" role=""/><member type="relation" ref="8" role=""/></relation>
  <node id="2" lat="51.7600" lon="-1.2610"/>
  <way id="50"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way>
  <relation id="8"><member type="way" ref="51" role=""/><member type="way" ref="50" role=""/>
    <member type="relation" ref="6" role=""/><member type="node" ref="1" role=""/>
    <member type="node" ref="9" role=""/><member type="relation" ref="7" role=""/></relation>
  <node id="1" lat="51.7600" lon="-1.2620"/>
</osm>
)";
  const RoadGraph g = read_osm(file, kFrame);
  std::filesystem::remove(file);
  EXPECT_EQ(g.stats.relations, 2);
  EXPECT_EQ(g.stats.relation_members, 10);
  // node 9 (twice), way 51 and relation 6; node 1 and relation 8 come later but are there
  EXPECT_EQ(g.stats.relation_members_missing, 4);
  EXPECT_EQ(g.stats.missing_node_refs, 1);  // way 50 is read before node 1
}

TEST(RasterMap, ProjectionAgainstKnownCoordinates) {
  const RoadGraph g = read_osm(kFixtures + "small.osm", kFrame);
  const auto node = [&](std::int64_t id) {
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
      if (g.node_ids[i] == id) return g.nodes[i];
    return Vec2{1e9, 1e9};
  };
  // Node 1 is the origin; node 4 is 0.0005 deg north and 0.002 deg east of it. Expected from
  // the WGS84 radii of curvature at 51.76 N: meridional M and prime vertical N.
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double phi = 51.76 * M_PI / 180, s2 = std::sin(phi) * std::sin(phi);
  const double M = a * (1 - e2) / std::pow(1 - e2 * s2, 1.5), N = a / std::sqrt(1 - e2 * s2);
  EXPECT_NEAR(node(1).x, 0.0, 1e-6);
  EXPECT_NEAR(node(1).y, 0.0, 1e-6);
  const Vec2 p4 = node(4);
  EXPECT_NEAR(p4.x, N * std::cos(phi) * 0.002 * M_PI / 180, 0.01);  // 137.98 m
  EXPECT_NEAR(p4.y, M * 0.0005 * M_PI / 180, 0.01);                 // 55.66 m
}

TEST(RasterMap, OxfordCutExtract) {
  const RoadGraph g = read_osm(kOxford, LocalFrame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0}));
  EXPECT_EQ(g.stats.nodes, 13414);
  EXPECT_EQ(g.stats.ways, 2240);
  EXPECT_EQ(g.stats.relations, 81);
  EXPECT_EQ(g.stats.highway_ways, 623);
  EXPECT_TRUE(g.stats.has_bounds);
  EXPECT_EQ(g.stats.nodes_outside_bounds, 1984);
  EXPECT_EQ(g.stats.relation_members, 7352);
  EXPECT_EQ(g.stats.relation_members_missing, 6549);
  EXPECT_GT(g.stats.drivable_ways, 200);
  EXPECT_GT(g.edges.size(), 1000u);
  EXPECT_EQ(g.stats.missing_node_refs, 0);  // ways are complete in this extract
  // Every projected node lies within a few km of the origin.
  for (const auto& p : g.nodes) EXPECT_LT(std::hypot(p.x, p.y), 2000.0);
}

TEST(RasterMap, JosmFileParses) {
  const RoadGraph g =
      read_osm(std::string(DGKIT_SOURCE_DIR) + "/tests/fixtures/osm/lanelet2_mapping_example_karlsruhe.osm.bz2",
               LocalFrame(FrameKind::kEnuWgs84, {49.0, 8.42, 0.0}));
  EXPECT_GT(g.stats.nodes, 1000);
  EXPECT_GT(g.stats.ways, 100);
  EXPECT_EQ(g.stats.highway_ways, 0);
  EXPECT_TRUE(g.edges.empty());
}

TEST(RasterMap, MissingNodeIsCountedOrStrictError) {
  const RoadGraph g = read_osm(kFixtures + "missing_node.osm", kFrame);
  EXPECT_EQ(g.stats.missing_node_refs, 1);
  EXPECT_EQ(g.stats.ways_with_missing_nodes, 1);
  EXPECT_EQ(g.stats.first_missing_way, 20);
  EXPECT_EQ(g.stats.first_missing_node, 99);
  ASSERT_EQ(g.ways.size(), 1u);  // nodes 1-2 kept; node 3 alone is dropped
  EXPECT_EQ(g.ways[0].nodes.size(), 2u);
  MapOptions strict;
  strict.strict = true;
  try {
    read_osm(kFixtures + "missing_node.osm", kFrame, strict);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_node.osm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("way 20 references node 99, which is not in the file"), std::string::npos)
        << e.what();
  }
}

TEST(RasterMap, TruncatedXmlNamesFileAndLine) {
  try {
    read_osm(kFixtures + "truncated.osm", kFrame);
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated.osm' line "), std::string::npos) << e.what();
    EXPECT_GT(e.line(), 4) << e.what();
  }
  EXPECT_THROW(read_osm(kFixtures + "nonexistent.osm", kFrame), DataError);
}

// A small synthetic graph: an L (0,0) -> (100,0) -> (100,100), two-way, plus a oneway shortcut
// (0,0) -> (100,100) that only goes north-east.
RoadGraph l_graph() {
  RoadGraph g;
  const auto a = g.add_node({0, 0}), b = g.add_node({100, 0}), c = g.add_node({100, 100});
  Way w;
  w.width_m = 6;
  w.nodes = {a, b, c};
  g.add_way(w);
  Way s;
  s.width_m = 6;
  s.direction = Direction::kForward;
  s.nodes = {a, c};
  g.add_way(s);
  g.finalize();
  return g;
}

TEST(RasterRoute, GraphShortestPathHonoursOneway) {
  const RoadGraph g = l_graph();
  Router r(g);
  // Goal at the far end of the L; the start near (10, 1) heading north-east would use the shortcut.
  ASSERT_TRUE(r.set_goal({100, 90}, M_PI / 2, 20));
  auto route = r.route_from({5, 5, M_PI / 4}, 20, 1e9);
  ASSERT_GE(route.size(), 3u);
  EXPECT_NEAR(route.back().x, 100, 1e-9);
  EXPECT_NEAR(route.back().y, 90, 1e-9);
  // Reverse direction: from the top going back to (0, 10) must take the L, not the oneway.
  Router back(g);
  ASSERT_TRUE(back.set_goal({0, 0.5}, M_PI, 20));
  route = back.route_from({100, 95, -M_PI / 2}, 20, 1e9);
  ASSERT_GE(route.size(), 3u);
  bool via_corner = false;
  for (const auto& p : route) via_corner |= std::hypot(p.x - 100, p.y) < 1e-9;
  EXPECT_TRUE(via_corner);
  // Cut at a length.
  route = back.route_from({100, 95, -M_PI / 2}, 20, 50);
  double len = 0;
  for (std::size_t i = 1; i < route.size(); ++i)
    len += std::hypot(route[i].x - route[i - 1].x, route[i].y - route[i - 1].y);
  EXPECT_NEAR(len, 50, 1e-9);
}

TEST(RasterRoute, SnappedFollowsEdgesAndExtends) {
  const RoadGraph g = l_graph();
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.76, -1.26, 0});
  // Ground truth 1.5 m to the left of the bottom edge, from x = 10 to 40.
  const Sequence seq = synthetic_drive({{10, 1.5}, {40, 1.5}}, 10, 10, frame, "s");
  const auto route = snapped_route(g, seq, 0, 10, 150);
  ASSERT_GE(route.size(), 3u);
  EXPECT_NEAR(route.front().y, 0.0, 1e-9);  // snapped onto the edge
  // Extended past the corner (100, 0) northwards.
  EXPECT_NEAR(route.back().x, 100, 1e-6);
  EXPECT_GT(route.back().y, 20);
  // gt-future: the drive itself.
  RouteOptions ro;
  const auto gt = gt_future_route(seq, 0, ro, 1e9);
  ASSERT_GE(gt.size(), 2u);
  EXPECT_NEAR(gt.front().x, 10, 1e-9);
  EXPECT_NEAR(gt.back().y, 1.5, 1e-6);
  EXPECT_GT(gt.back().x, 35);
}

}  // namespace
}  // namespace dgkit::map
