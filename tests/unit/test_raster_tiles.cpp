// dgkit::rasterize — the lazily tiled scene against the whole-map surface: crops over tile
// borders and corners, area, edges on a tile border, concurrent first queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "dgkit/core/error.hpp"
#include "dgkit/rasterize/coverage.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {
namespace {

const std::string kOxford = std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2";

double area(const Triangle& t) {
  return 0.5 * std::abs((t.b.x - t.a.x) * (t.c.y - t.a.y) - (t.c.x - t.a.x) * (t.b.y - t.a.y));
}

// Largest difference of channel ch between two crops, and the pixel where it is.
int max_diff(const CropImage& a, const CropImage& b, int ch, int& at_u, int& at_v) {
  int worst = 0;
  for (int v = 0; v < a.height; ++v)
    for (int u = 0; u < a.width; ++u) {
      const int d = std::abs(static_cast<int>(a.at(u, v, ch)) - static_cast<int>(b.at(u, v, ch)));
      if (d > worst) worst = d, at_u = u, at_v = v;
    }
  return worst;
}

void expect_same_crops(const Scene& whole, const Scene& tiled, const std::vector<Pose2>& poses) {
  Rasterizer rw(whole, CropOptions{}), rt(tiled, CropOptions{});
  CropImage a, b;
  for (const auto& p : poses) {
    rw.render(p, {}, a);
    rt.render(p, {}, b);
    for (int ch = 0; ch < 2; ++ch) {
      int u = -1, v = -1;
      EXPECT_LE(max_diff(a, b, ch, u, v), 1)
          << (ch ? "edges" : "road") << " at pose " << p.x << "," << p.y << "," << p.yaw << " pixel " << u << "," << v;
    }
  }
}

class RasterTilesOxford : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    graph_ = new RoadGraph(map::read_osm(kOxford, LocalFrame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0})));
    whole_ = new Scene(build_road_surface(*graph_));
  }
  static void TearDownTestSuite() {
    delete whole_;
    delete graph_;
  }
  static RoadGraph* graph_;
  static Scene* whole_;
};
RoadGraph* RasterTilesOxford::graph_ = nullptr;
Scene* RasterTilesOxford::whole_ = nullptr;

TEST_F(RasterTilesOxford, CropsOverTileCornersAndBordersMatchTheWholeSurface) {
  // Crops centred on tile corners, on tile borders and between them, at several headings.
  std::vector<Pose2> poses;
  for (int i = -2; i <= 2; ++i)
    for (int j = -1; j <= 1; ++j)
      for (const double yaw : {0.0, 0.7, 2.9}) {
        poses.push_back({256.0 * i, 256.0 * j, yaw});
        poses.push_back({256.0 * i + 128.0, 256.0 * j, yaw + 0.3});
        poses.push_back({256.0 * i, 256.0 * j + 77.0, yaw - 1.0});
      }
  for (const double tile_m : {256.0, 100.0}) {
    SceneOptions so;
    so.tile_m = tile_m;
    const Scene tiled(*graph_, so);
    expect_same_crops(*whole_, tiled, poses);
    EXPECT_GT(tiled.stats().tiles_built, 4u);
    EXPECT_LT(tiled.stats().tiles_built, tiled.stats().tiles);
  }
}

TEST_F(RasterTilesOxford, QueriesReportEachPrimitiveOnce) {
  // The road layer adds each outline crossing once: a primitive reported twice would double it.
  const Scene tiled(*graph_);
  Candidates c;
  std::size_t seen = 0;
  for (int i = -6; i <= 6; ++i)
    for (int j = -4; j <= 4; ++j)
      for (const Scene* s : {static_cast<const Scene*>(whole_), &tiled}) {
        s->query({97.0 * i, 83.0 * j}, 112.0, c);
        const auto once = [](auto v) {
          std::sort(v.begin(), v.end());
          return std::adjacent_find(v.begin(), v.end()) == v.end();
        };
        EXPECT_TRUE(once(c.triangles) && once(c.outline)) << "query at " << 97 * i << "," << 83 * j;
        seen += c.outline.size();
      }
  EXPECT_GT(seen, 1000u);
}

TEST_F(RasterTilesOxford, RoadLayerIsTheCandidateTrianglesCoverage) {
  // Crops draw the road from the surface's outline; the triangles themselves, each filled, must
  // give the same layer (whole and tiled scenes, windows over the map's edge and inside it).
  const Scene tiled(*graph_);
  const CropOptions o;
  CropImage img;
  Candidates c;
  Coverage cov;
  std::vector<std::uint8_t> plane(static_cast<std::size_t>(o.width) * o.height);
  for (const Scene* s : {static_cast<const Scene*>(whole_), &tiled}) {
    Rasterizer r(*s, o);
    for (int i = 0; i < 24; ++i) {
      const Pose2 p{-700.0 + 61.0 * i, -300.0 + 29.0 * i, 0.37 * i};
      r.render(p, {}, img);
      const auto [centre, radius] = r.window_disc(p);
      s->query(centre, radius, c);
      cov.reset(o.width, o.height, o.subsamples);
      const auto px = r.to_pixel_of(p);
      for (const Triangle* t : c.triangles) cov.fill_triangle(px(t->a), px(t->b), px(t->c));
      cov.to_8bit(plane.data());
      int worst = 0, differ = 0, road = 0;
      for (int v = 0; v < o.height; ++v)
        for (int u = 0; u < o.width; ++u) {
          const int want = plane[static_cast<std::size_t>(v) * o.width + u], d = std::abs(img.at(u, v, 0) - want);
          worst = std::max(worst, d);
          differ += d > 0;
          road += want > 0;
        }
      EXPECT_LE(worst, 1) << "pose " << i;
      EXPECT_LE(differ, 8) << "pose " << i;  // of 80 000 pixels
      if (i == 12) {
        EXPECT_GT(road, 2000);
      }
    }
  }
}

TEST_F(RasterTilesOxford, TilesCoverTheSameAreaAndBuildOnlyWhatIsQueried) {
  const Scene tiled(*graph_);
  EXPECT_EQ(tiled.stats().tiles_built, 0u);
  Candidates c;
  tiled.query({10, 10}, 1.0, c);
  EXPECT_EQ(tiled.stats().tiles_built, 1u);
  tiled.query({0, 0}, 1e5, c);  // everything
  EXPECT_EQ(tiled.stats().tiles_built, tiled.stats().tiles);
  double a_tiled = 0, a_whole = 0;
  for (const Triangle* t : c.triangles) a_tiled += area(*t);
  Candidates w;
  whole_->query({0, 0}, 1e5, w);
  for (const Triangle* t : w.triangles) a_whole += area(*t);
  EXPECT_NEAR(a_tiled, a_whole, 1e-6 * a_whole);
  // Kerbs: the same total length (the tiles' own sides are not kerbs, nothing counted twice).
  const auto length = [](const std::vector<const OutlineEdge*>& v, bool kerbs) {
    double l = 0;
    for (const OutlineEdge* e : v)
      if (e->kerb == kerbs) l += std::hypot(e->b.x - e->a.x, e->b.y - e->a.y);
    return l;
  };
  EXPECT_NEAR(length(c.outline, true), length(w.outline, true), 1e-6 * length(w.outline, true));
  EXPECT_EQ(length(w.outline, false), 0.0);
  EXPECT_GT(length(c.outline, false), 1000.0);  // tile sides the road crosses
}

TEST_F(RasterTilesOxford, ConcurrentFirstQueriesBuildEachTileOnce) {
  const Scene tiled(*graph_);
  const Pose2 pose{0, 0, 0.4};
  CropImage want;
  Rasterizer(*whole_, CropOptions{}).render(pose, {}, want);
  std::vector<CropImage> got(4);
  std::vector<std::thread> threads;
  for (auto& img : got)
    threads.emplace_back([&] {
      set_denormal_flags_for_this_thread();
      Rasterizer(tiled, CropOptions{}).render(pose, {}, img);
    });
  for (auto& t : threads) t.join();
  for (const auto& img : got) EXPECT_EQ(img.pixels, got[0].pixels);
  int u = 0, v = 0;
  EXPECT_LE(max_diff(want, got[0], 0, u, v), 1);
  const auto s = tiled.stats();
  EXPECT_LE(s.tiles_built, 4u);  // a 224 m disc reaches at most 2 x 2 tiles of 256 m
  EXPECT_GE(s.tiles_built, 1u);
}

// A road whose kerb lies exactly on a tile side (y = 0), one crossing tile sides (x = 0, 256)
// and one ending on a corner: the edge layer has no seams and no doubled lines there.
TEST(RasterTiles, KerbsOnAndAcrossTileSidesHaveNoSeams) {
  RoadGraph g;
  const auto a = g.add_node({-300, 3}), b = g.add_node({600, 3});
  const auto c = g.add_node({128, -300}), d = g.add_node({128, -40});
  const auto e = g.add_node({-100, -100}), f = g.add_node({256, 256});
  Way w1, w2, w3;
  w1.width_m = 6;  // kerbs at y = 0 and y = 6
  w1.nodes = {a, b};
  w2.width_m = 7;
  w2.nodes = {c, d};
  w3.width_m = 5;
  w3.nodes = {e, f};
  g.add_way(w1);
  g.add_way(w2);
  g.add_way(w3);
  g.finalize();
  const Scene whole(build_road_surface(g)), tiled(g);
  std::vector<Pose2> poses;
  for (const double x : {-40.0, 0.0, 100.0, 256.0})
    for (const double yaw : {0.0, M_PI / 2, 0.25, M_PI / 4}) poses.push_back({x, 0.0, yaw});
  poses.push_back({256, 256, 1.0});
  expect_same_crops(whole, tiled, poses);
  // Along the road across x = 0: road full, edges only at its kerbs.
  CropImage img;
  Rasterizer(tiled, CropOptions{}).render({-40, 3, 0}, {}, img);  // ego on the centre line, row 100
  for (int u = 0; u < 400; ++u) {
    EXPECT_EQ(img.at(u, 100, 0), 255) << u;
    EXPECT_EQ(img.at(u, 100, 1), 0) << u;
  }
}

TEST(RasterTiles, OptionsAreChecked) {
  RoadGraph g;
  SceneOptions so;
  so.tile_m = 0;
  EXPECT_NE(so.check().find("tile_m = 0"), std::string::npos);
  EXPECT_THROW(Scene(g, so), UsageError);
  const Scene empty(g);
  Candidates c;
  empty.query({0, 0}, 100, c);
  EXPECT_TRUE(c.triangles.empty());
  EXPECT_EQ(empty.stats().tiles, 0u);
}

}  // namespace
}  // namespace dgkit::rasterize
