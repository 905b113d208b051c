// dgkit::rasterize — MapOptions::region: a graph of only the ways that reach a region gives the
// whole map's crops and routes there, bit for bit, read fresh or from the graph cache.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "dgkit/rasterize/frames.hpp"
#include "dgkit/map/cache.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/rasterize/scene.hpp"
#include "synthetic.hpp"

namespace dgkit::rasterize {
namespace {

using namespace dgkit::map;

const std::string kOxford = std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2";
const LocalFrame kFrame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0});

// Crops of 200 x 100 px at 0.5 m/px: a region small enough to leave part of the extract out.
CropOptions small_crops() {
  CropOptions co;
  co.width = 200;
  co.height = 100;
  return co;
}

// Every fifth frame's graph route and crop (road, edges, route) on g.
std::vector<std::vector<std::uint8_t>> crops_of(const RoadGraph& g, const Dataset& ds, const RouteOptions& ro,
                                                std::vector<std::vector<Vec2>>& routes) {
  const Scene scene(g);
  const CropOptions co = small_crops();
  const FrameRouter fr(ds, g, ro, co);
  Rasterizer r(scene, co);
  std::vector<std::vector<std::uint8_t>> out;
  CropImage img;
  for (std::size_t i = 0; i < ds.sequences[0].frames.size(); i += 5) {
    const Pose2 p = fr.pose(0, i);
    routes.push_back(fr.route(0, i, p));
    r.render(p, routes.back(), img);
    out.push_back(img.pixels);
  }
  return out;
}

// A drive of about 200 m along the graph near the extract's centre, with graph routes to its
// end: the region graph is a fraction of the map, and every route and crop is the whole map's.
TEST(RasterRegion, CropsAndRoutesInTheRegionAreTheWholeMapsBitForBit) {
  const RoadGraph whole = read_map(kOxford, kFrame);
  // From the node nearest (-250, -50) to the first node about 150 m from it with a path.
  const auto nearest = [&](Vec2 q) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < whole.nodes.size(); ++i)
      if (std::hypot(whole.nodes[i].x - q.x, whole.nodes[i].y - q.y) <
          std::hypot(whole.nodes[best].x - q.x, whole.nodes[best].y - q.y))
        best = i;
    return whole.nodes[best];
  };
  const Vec2 from = nearest({-250.0, -50.0});
  std::vector<Vec2> path;
  for (std::size_t i = 0; i < whole.nodes.size() && path.size() < 3; ++i) {
    const Vec2 to = whole.nodes[i];
    const double d = std::hypot(to.x - from.x, to.y - from.y);
    if (d > 120.0 && d < 180.0) path = shortest_path(whole, from, to, 30.0);
  }
  ASSERT_GT(path.size(), 2u);
  Dataset ds;
  ds.sequences.push_back(synthetic_drive(path, 8.0, 10.0, kFrame, "drive"));
  RouteOptions ro;
  ro.source = RouteSource::kGraph;
  MapOptions mo;
  mo.region = map_region(ds.sequences, small_crops(), ro);
  ASSERT_TRUE(mo.region);
  const RoadGraph part = read_map(kOxford, kFrame, mo);
  EXPECT_LT(part.ways.size(), whole.ways.size()) << "region " << mo.region->min_x << "," << mo.region->min_y << " .. "
                                                 << mo.region->max_x << "," << mo.region->max_y;
  EXPECT_GT(part.ways.size(), 0u);
  std::vector<std::vector<Vec2>> rw, rp;
  const auto cw = crops_of(whole, ds, ro, rw);
  const auto cp = crops_of(part, ds, ro, rp);
  ASSERT_EQ(cw.size(), cp.size());
  std::size_t with_route = 0;
  for (std::size_t i = 0; i < cw.size(); ++i) {
    ASSERT_EQ(rw[i].size(), rp[i].size()) << "frame " << 5 * i;
    for (std::size_t k = 0; k < rw[i].size(); ++k) {
      EXPECT_EQ(rw[i][k].x, rp[i][k].x);
      EXPECT_EQ(rw[i][k].y, rp[i][k].y);
    }
    with_route += rw[i].size() >= 2;
    EXPECT_TRUE(cw[i] == cp[i]) << "crop of frame " << 5 * i << " differs";
  }
  EXPECT_GT(with_route, cw.size() / 2);
  // The graph cache serves the same region graph (the cache file holds the whole map).
  const auto cache = test::temp_dir("region-cache") / "oxford.dgkit-graph";
  MapCacheReport rep;
  (void)read_map_cached(kOxford, kFrame, {}, cache, rep);
  ASSERT_TRUE(rep.written);
  const RoadGraph cached = read_map_cached(kOxford, kFrame, mo, cache, rep);
  ASSERT_TRUE(rep.hit);
  ASSERT_EQ(cached.nodes.size(), part.nodes.size());
  for (std::size_t i = 0; i < part.nodes.size(); ++i) {
    EXPECT_EQ(cached.nodes[i].x, part.nodes[i].x);
    EXPECT_EQ(cached.nodes[i].y, part.nodes[i].y);
  }
  EXPECT_EQ(cached.edges.size(), part.edges.size());
  EXPECT_EQ(cached.stats.drivable_ways, whole.stats.drivable_ways);  // the file's counts
}

// A way is kept when a segment crosses the region although none of its nodes is in it; a way
// far away is dropped, and so are the nodes only it uses.
TEST(RasterRegion, KeepsWaysCrossingTheRegionAndDropsTheRest) {
  const auto file = test::temp_dir("region-osm") / "cross.osm";
  std::ofstream(file) << R"(<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6" generator="dgkit test">
  <node id="1" lat="51.7598" lon="-1.3340"/>
  <node id="2" lat="51.7598" lon="-1.1894"/>
  <node id="3" lat="51.7868" lon="-1.2700"/>
  <node id="4" lat="51.7868" lon="-1.2500"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way>
  <way id="11"><nd ref="3"/><nd ref="4"/><tag k="highway" v="primary"/></way>
</osm>
)";
  MapOptions mo;
  mo.region = MapRegion{-100.0, -100.0, 100.0, 100.0};  // the first way (10 km long) crosses it
  const RoadGraph g = read_map(file, kFrame, mo);
  ASSERT_EQ(g.ways.size(), 1u);
  EXPECT_EQ(g.ways[0].osm_id, 10);
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.node_ids[0], 1);
  EXPECT_EQ(g.node_ids[1], 2);
  EXPECT_LT(g.nodes[0].x, -4000.0);
  EXPECT_GT(g.nodes[1].x, 4000.0);
  EXPECT_EQ(read_map(file, kFrame).ways.size(), 2u);
}

}  // namespace
}  // namespace dgkit::rasterize
