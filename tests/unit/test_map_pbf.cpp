// dgkit::map reads OSM PBF: the XML fixtures re-encoded as PBF by libosmium's own writer
// give the same road graph (stats, ways, edges, projected nodes).
#include <gtest/gtest.h>

#include <filesystem>
#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/map/graph.hpp"
#include "synthetic.hpp"

namespace dgkit::map {
namespace {

namespace fs = std::filesystem;

// Copies an OSM file into PBF (dense nodes, the usual encoding of planet extracts).
fs::path to_pbf(const fs::path& in, const fs::path& out) {
  osmium::io::Reader reader(in.string());
  osmium::io::Header header = reader.header();
  osmium::io::Writer writer(out.string(), header, osmium::io::overwrite::allow);
  while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
  writer.close();
  reader.close();
  return out;
}

void expect_same_graph(const RoadGraph& a, const RoadGraph& b) {
  EXPECT_EQ(a.stats.nodes, b.stats.nodes);
  EXPECT_EQ(a.stats.ways, b.stats.ways);
  EXPECT_EQ(a.stats.relations, b.stats.relations);
  EXPECT_EQ(a.stats.highway_ways, b.stats.highway_ways);
  EXPECT_EQ(a.stats.drivable_ways, b.stats.drivable_ways);
  EXPECT_EQ(a.stats.has_bounds, b.stats.has_bounds);
  EXPECT_EQ(a.stats.nodes_outside_bounds, b.stats.nodes_outside_bounds);
  EXPECT_EQ(a.stats.relation_members, b.stats.relation_members);
  EXPECT_EQ(a.stats.relation_members_missing, b.stats.relation_members_missing);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  ASSERT_EQ(a.ways.size(), b.ways.size());
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    ASSERT_EQ(a.node_ids[i], b.node_ids[i]);
    // PBF stores coordinates in 1e-7 degree units, as libosmium does in memory for XML too.
    EXPECT_NEAR(a.nodes[i].x, b.nodes[i].x, 1e-6);
    EXPECT_NEAR(a.nodes[i].y, b.nodes[i].y, 1e-6);
  }
  for (std::size_t i = 0; i < a.ways.size(); ++i) {
    EXPECT_EQ(a.ways[i].osm_id, b.ways[i].osm_id);
    EXPECT_EQ(a.ways[i].direction, b.ways[i].direction);
    EXPECT_DOUBLE_EQ(a.ways[i].width_m, b.ways[i].width_m);
  }
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    EXPECT_EQ(a.edges[i].from, b.edges[i].from);
    EXPECT_EQ(a.edges[i].to, b.edges[i].to);
  }
}

TEST(RasterMapPbf, SmallFileAndOxfordGiveTheSameGraphAsXml) {
  const auto dir = test::temp_dir("raster-pbf");
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7600, -1.2620, 0.0});
  for (const std::string& src : {std::string(DGKIT_SOURCE_DIR) + "/tests/fixtures/osm/small.osm",
                                 std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2"}) {
    SCOPED_TRACE(src);
    const auto pbf = to_pbf(src, dir / (fs::path(src).stem().stem().string() + ".osm.pbf"));
    ASSERT_GT(fs::file_size(pbf), 0u);
    expect_same_graph(read_osm(src, frame), read_osm(pbf, frame));
  }
}

TEST(RasterMapPbf, TruncatedPbfIsADataErrorNamingTheFile) {
  const auto dir = test::temp_dir("raster-pbf-bad");
  const auto pbf = to_pbf(std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2", dir / "oxford.osm.pbf");
  fs::resize_file(pbf, fs::file_size(pbf) / 2);
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7600, -1.2620, 0.0});
  try {
    (void)read_osm(pbf, frame);
    FAIL() << "a truncated PBF was read without error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("oxford.osm.pbf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dgkit::map
