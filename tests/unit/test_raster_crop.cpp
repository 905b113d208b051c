// dgkit::rasterize — crop geometry to the pixel, determinism, batch resume and shards.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/surface.hpp"
#include "synthetic.hpp"

namespace dgkit::rasterize {
namespace {

RoadGraph straight_road(double heading, double width) {
  RoadGraph g;
  const double c = std::cos(heading), s = std::sin(heading);
  const auto a = g.add_node({-500 * c, -500 * s}), b = g.add_node({0, 0}), e = g.add_node({500 * c, 500 * s});
  Way w;
  w.width_m = width;
  w.nodes = {a, b, e};
  g.add_way(w);
  g.finalize();
  return g;
}

struct RoadCase {
  double heading;
  double ego_left;  // m, ego offset to the left of the road centre
  int first_row, last_row;
};

class RasterCropGeometry : public ::testing::TestWithParam<RoadCase> {};

TEST_P(RasterCropGeometry, StraightRoadAtKnownHeadingToThePixel) {
  const RoadCase rc = GetParam();
  const RoadGraph g = straight_road(rc.heading, 10.0);
  Scene scene(build_road_surface(g));
  Rasterizer r(scene, CropOptions{});  // 400x200, 0.5 m/px, ego at (100, 100)
  const double c = std::cos(rc.heading), s = std::sin(rc.heading);
  CropImage img;
  r.render({-s * rc.ego_left + 30 * c, c * rc.ego_left + 30 * s, rc.heading}, {}, img);
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 200);
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 400; u += 7) {
      const int want = (v >= rc.first_row && v <= rc.last_row) ? 255 : 0;
      ASSERT_EQ(img.at(u, v, 0), want) << "u " << u << " v " << v;
    }
  // Road edges: 1.5 px lines centred on the boundary rows.
  EXPECT_GT(img.at(200, rc.first_row, 1), 100);
  EXPECT_GT(img.at(200, rc.first_row - 1, 1), 100);
  EXPECT_EQ(img.at(200, (rc.first_row + rc.last_row) / 2, 1), 0);
  EXPECT_EQ(img.at(200, 100, 2), 0);  // no route given
}

// A 10 m road at 0.5 m/px covers 20 rows; centred on the ego row 100 it is rows 90..109; the
// ego 3 m left of the centre sees it 6 rows lower.
INSTANTIATE_TEST_SUITE_P(Headings, RasterCropGeometry,
                         ::testing::Values(RoadCase{0.0, 0.0, 90, 109}, RoadCase{M_PI / 2, 0.0, 90, 109},
                                           RoadCase{0.3, 0.0, 90, 109}, RoadCase{-2.5, 3.0, 96, 115},
                                           RoadCase{0.0, -4.0, 82, 101}));

TEST(RasterCrop, RouteAheadAndDeterministicPng) {
  const RoadGraph g = straight_road(0.0, 10.0);
  Scene scene(build_road_surface(g));
  Rasterizer r(scene, CropOptions{});
  CropImage a, b;
  const std::vector<Vec2> route{{0, 0}, {100, 0}};
  r.render({0, 0, 0}, route, a);
  // Route 3 m wide from the ego forwards: rows 97..102, columns from 100 to 300.
  EXPECT_EQ(a.at(150, 97, 2), 255);
  EXPECT_EQ(a.at(150, 102, 2), 255);
  EXPECT_EQ(a.at(150, 95, 2), 0);
  EXPECT_EQ(a.at(150, 104, 2), 0);
  EXPECT_EQ(a.at(50, 100, 2), 0);   // behind the ego
  EXPECT_EQ(a.at(350, 100, 2), 0);  // past the route's end
  Rasterizer r2(scene, CropOptions{});
  r2.render({0, 0, 0}, route, b);
  EXPECT_EQ(encode_png(a), encode_png(b));
  // Ego option: at the centre of the crop the road moves with it.
  CropOptions centred;
  centred.ego_u = 0.5;
  centred.ego_v = 0.25;
  Rasterizer rc(scene, centred);
  rc.render({0, 0, 0}, {}, a);
  EXPECT_EQ(a.at(200, 40, 0), 255);  // ego row 50, road rows 40..59
  EXPECT_EQ(a.at(200, 59, 0), 255);
  EXPECT_EQ(a.at(200, 39, 0), 0);
  EXPECT_EQ(a.at(200, 60, 0), 0);
}

TEST(RasterCrop, OptionsAreChecked) {
  CropOptions c;
  c.resolution = -1;
  EXPECT_NE(c.check().find("resolution = -1"), std::string::npos);
  c = {};
  c.ego_u = 1.5;
  EXPECT_NE(c.check().find("ego_u"), std::string::npos);
}

TEST(RasterSurface, UnionIsDisjointAndCoversTheWays) {
  // A cross of two 10 m roads: the union's triangles have the area of the cross (+ end caps).
  RoadGraph g;
  const auto a = g.add_node({-50, 0}), b = g.add_node({50, 0}), c = g.add_node({0, -50}), d = g.add_node({0, 50});
  Way w1, w2;
  w1.width_m = w2.width_m = 10;
  w1.nodes = {a, b};
  w2.nodes = {c, d};
  g.add_way(w1);
  g.add_way(w2);
  g.finalize();
  const RoadSurface s = build_road_surface(g);
  double area = 0;
  for (const auto& t : s.triangles)
    area += 0.5 * std::abs((t.b.x - t.a.x) * (t.c.y - t.a.y) - (t.c.x - t.a.x) * (t.b.y - t.a.y));
  const double cap = 0.5 * 12 * 25 * std::sin(2 * M_PI / 12) * 0.5;  // half a 12-gon of radius 5
  EXPECT_NEAR(area, 2 * 100 * 10 - 100 + 4 * cap, 0.5);
  EXPECT_EQ(s.polygons, 1u);
  EXPECT_EQ(s.holes, 0u);
}

// A dataset of two sequences driving along a straight road through the origin.
std::filesystem::path make_dataset(const std::string& tag) {
  const auto root = test::temp_dir(tag);
  DatasetWriter w(root);
  Manifest m;
  m.source_kind = "synthetic";
  m.origin = {51.76, -1.26, 0};
  std::vector<Sequence> seqs{test::make_sequence("a", "x", 7, 0.1, test::straight(5, 0.0, -100, 0)),
                             test::make_sequence("b", "x", 6, 0.1, test::straight(5, 0.0, 0, 0))};
  const std::vector<std::uint8_t> image{0x89, 'P', 'N', 'G'};  // never decoded here
  for (auto& s : seqs) {
    m.sequences.push_back(s.info);
    for (const auto& f : s.frames) w.put_file(f.image, image);
  }
  w.commit(m, seqs);
  return root;
}

TEST(RasterBatch, ShardsAreDisjointCompleteAndResumable) {
  const auto root = make_dataset("raster-batch");
  ReadOptions ro;
  ro.check_images = false;
  ro.verify_checksums = false;
  const Dataset ds = read_dataset(root, ro);
  const RoadGraph g = straight_road(0.0, 8.0);
  Scene scene(build_road_surface(g));
  BatchOptions bo;
  bo.crop.width = 64;
  bo.crop.height = 32;
  bo.route.source = RouteSource::kGraph;
  const nlohmann::json record = {{"test", 1}};
  std::set<std::string> seen;
  std::int64_t no_route = 0;
  for (int k = 0; k < 3; ++k) {
    bo.shard_index = k;
    bo.shard_count = 3;
    const auto rep = run_batch(ds, g, scene, bo, record);
    EXPECT_EQ(rep.frames, 13);
    EXPECT_EQ(rep.written, rep.selected);
    no_route += rep.no_route;
    const std::string idx = read_file(rep.index);
    std::size_t pos = idx.find('\n') + 1;
    while (pos < idx.size()) {
      const auto nl = idx.find('\n', pos);
      EXPECT_TRUE(seen.insert(idx.substr(pos, nl - pos)).second) << "duplicate row";
      pos = nl + 1;
    }
  }
  EXPECT_EQ(seen.size(), 13u);
  EXPECT_EQ(no_route, 0);  // every frame, the last one included, gets a route to its goal
  EXPECT_FALSE(std::filesystem::exists(root / "routemaps/default/index.csv"));
  const auto merged = merge_shards(ds, "default");
  EXPECT_EQ(merged.frames, 13);
  const std::string index = read_file(root / "routemaps/default/index.csv");
  EXPECT_EQ(index.substr(0, index.find('\n', 21) + 1), "sequence,index,image\na,0,routemaps/default/a/000000.png\n");
  EXPECT_TRUE(std::filesystem::exists(root / "routemaps/default/routemaps.json"));

  // Resume: one crop lost (and a temporary left by a kill) is re-made, byte-identical.
  const auto crop = root / "routemaps/default/b/000003.png";
  const std::string before = read_file(crop);
  std::filesystem::remove(crop);
  write_file_atomic(root / "routemaps/default/b/000004.png.dgkit-tmp", std::string("half"));
  bo.shard_index = 0;
  bo.shard_count = 1;
  const auto rep = run_batch(ds, g, scene, bo, record);
  EXPECT_EQ(rep.written, 1);
  EXPECT_EQ(rep.kept, 12);
  EXPECT_EQ(read_file(crop), before);
  EXPECT_FALSE(std::filesystem::exists(root / "routemaps/default/b/000004.png.dgkit-tmp"));
  EXPECT_EQ(read_file(root / "routemaps/default/index.csv"), index);

  // Other options into the same set are refused.
  bo.crop.resolution = 0.25;
  EXPECT_THROW(run_batch(ds, g, scene, bo, {{"test", 2}}), UsageError);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace dgkit::rasterize
