// dgkit::synth renderer: the world (OSM areas, road surface, markings, buildings) and the
// camera, checked against the pinhole projection computed here on hand-made worlds.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/map/areas.hpp"
#include "dgkit/synth/render.hpp"

namespace dgkit::synth {
namespace {

using map::Area;
using map::AreaKind;
using map::RoadGraph;
using map::Vec2;

const std::string kFixtures = std::string(DGKIT_SOURCE_DIR) + "/tests/fixtures/osm/";
const std::string kOxford = std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2";
const LocalFrame kFrame(FrameKind::kEnuWgs84, {51.7600, -1.2620, 0.0});

constexpr double kF = 200.0, kCx = 159.5, kCy = 119.5, kH = 1.5;
CameraModel test_camera(double cy = kCy) { return {320, 240, kF, kF, kCx, cy}; }

// A two-way road through the given points.
RoadGraph road(std::vector<Vec2> pts, double width, map::Direction dir = map::Direction::kBoth, int lanes = 0) {
  RoadGraph g;
  map::Way w;
  w.width_m = width;
  w.cls = map::RoadClass::kResidential;
  w.direction = dir;
  w.lanes = lanes;
  for (const auto& p : pts) w.nodes.push_back(g.add_node(p));
  g.add_way(w);
  g.finalize();
  return g;
}

WorldOptions no_kerbs() {
  WorldOptions o;
  o.kerb_height_m = 0.0;
  return o;
}

// A straight road 8 m wide whose centre line is 1.5 m left of the camera, along x (east; the
// camera heads east) or along y (north; the camera heads north), and the same world with the
// road far behind the camera.
constexpr double kLeftEdge = 5.5, kRightEdge = -2.5;  // lateral offsets of the edges (m, left +)
std::shared_ptr<const World> road_world(bool north = false) {
  return World::from_parts(north ? road({{-1.5, -200}, {-1.5, 400}}, 8.0) : road({{-200, 1.5}, {400, 1.5}}, 8.0), {},
                           {}, no_kerbs());
}
std::shared_ptr<const World> empty_world(std::vector<Area> buildings = {}) {
  return World::from_parts(road({{-300, -1000}, {-200, -1000}}, 8.0), std::move(buildings), {}, no_kerbs());
}

CameraPose level_pose(double pitch_down = 0.0, double yaw = 0.0) {
  return camera_pose({0, 0, 0}, yaw, 0.0, 0.0, CameraMount{0.0, 0.0, kH, pitch_down});
}

Style plain(const std::string& name = "ClearNoon") {
  Style s = style(name);
  s.fog_density = 0;
  s.rain = 0;
  s.wet = 0;
  s.noise_sigma = 0;
  return s;
}

bool differs(const cv::Mat& a, const cv::Mat& b, int v, int u) {
  const auto p = a.at<cv::Vec3b>(v, u), q = b.at<cv::Vec3b>(v, u);
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(p[k]) - int(q[k])) > 1) return true;
  return false;
}

// First and last column of row v where img differs from ref (-1 when none).
std::pair<int, int> changed_span(const cv::Mat& img, const cv::Mat& ref, int v) {
  int first = -1, last = -1;
  for (int u = 0; u < img.cols; ++u)
    if (differs(img, ref, v, u)) {
      if (first < 0) first = u;
      last = u;
    }
  return {first, last};
}

// The road edges at image row v, by the pinhole projection: the ground row v lies
// X = h fy / (v - cy) ahead; a lateral offset y (left +) maps to u = cx - fx y / X.
void expect_road_edges(const cv::Mat& img, const cv::Mat& ref, int v, const std::string& what) {
  const double X = kH * kF / (v - kCy);
  const double left = kCx - kF * kLeftEdge / X, right = kCx - kF * kRightEdge / X;
  const auto [first, last] = changed_span(img, ref, v);
  EXPECT_NEAR(first, std::ceil(left), 1.0) << what << " row " << v;
  EXPECT_NEAR(last, std::floor(right), 1.0) << what << " row " << v;
  for (int u = first; u <= last; ++u) ASSERT_TRUE(differs(img, ref, v, u)) << what << " u " << u;
}

TEST(SynthRender, RoadEdgesWhereThePinholeProjects) {
  const auto e = empty_world();
  const Style s = plain();
  for (bool north : {false, true}) {
    const double yaw = north ? M_PI / 2 : 0.0;
    const auto w = road_world(north);
    const cv::Mat img = render(*w, level_pose(0.0, yaw), test_camera(), s, 1);
    const cv::Mat ref = render(*e, level_pose(0.0, yaw), test_camera(), s, 1);
    ASSERT_EQ(img.rows, 240);
    ASSERT_EQ(img.cols, 320);
    ASSERT_EQ(img.type(), CV_8UC3);
    for (int v : {128, 135, 150, 160}) expect_road_edges(img, ref, v, north ? "north" : "east");
    // Above the horizon the two worlds look the same.
    for (int v = 0; v < 119; v += 7) EXPECT_EQ(changed_span(img, ref, v).first, -1) << v;
  }
}

TEST(SynthRender, CentreLineDashesWhereTheyAre) {
  // The road of road_world() starts at x = -200, so its centre-line dashes cover x in
  // [-200 + 9k, -197 + 9k]: [7, 10] m is paint, [10, 16] m asphalt. Ground distance X is seen
  // at row v = cy + h fy / X and the centre line (1.5 m left) at u = cx - fx 1.5 / X.
  const auto w = road_world();
  const cv::Mat img = render(*w, level_pose(), test_camera(), plain(), 1);
  cv::Mat gray;
  cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
  auto at_distance = [&](double X) {
    const int v = static_cast<int>(std::lround(kCy + kH * kF / X));
    const int u = static_cast<int>(std::lround(kCx - kF * 1.5 / X));
    return static_cast<int>(gray.at<std::uint8_t>(v, u));
  };
  auto asphalt = [&](double X) {  // 1 m to the right of the centre line, same distance
    const int v = static_cast<int>(std::lround(kCy + kH * kF / X));
    const int u = static_cast<int>(std::lround(kCx - kF * 0.5 / X));
    return static_cast<int>(gray.at<std::uint8_t>(v, u));
  };
  for (double X : {7.8, 8.5, 9.2}) EXPECT_GT(at_distance(X), asphalt(X) + 40) << "paint at " << X;
  for (double X : {11.5, 13.0, 14.5}) EXPECT_LT(std::abs(at_distance(X) - asphalt(X)), 20) << X;
}

TEST(SynthRender, HorizonRowIsCyForALevelCamera) {
  const auto e = empty_world();
  // White sky, no sun, dim ground: the first dark row is the horizon.
  Style s = plain();
  s.sky_zenith = s.sky_horizon = {1.0, 1.0, 1.0};
  s.sun_intensity = 0.0;
  s.ambient = 0.2;
  auto first_ground_row = [&](const CameraModel& cam, double pitch) {
    const cv::Mat img = render(*e, level_pose(pitch), cam, s, 1);
    cv::Mat gray;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    for (int v = 0; v < gray.rows; ++v)
      if (gray.at<std::uint8_t>(v, cam.width / 2) < 128) return v;
    return -1;
  };
  EXPECT_EQ(first_ground_row(test_camera(119.5), 0.0), 120);
  EXPECT_EQ(first_ground_row(test_camera(80.2), 0.0), 81);
  EXPECT_EQ(first_ground_row(test_camera(150.7), 0.0), 151);
  // Pitched down by 0.1 rad: the horizon rises by fy tan(0.1).
  const double v = kCy - kF * std::tan(0.1);
  EXPECT_EQ(first_ground_row(test_camera(), 0.1), static_cast<int>(std::ceil(v)));
}

Area box_building(double x0, double x1, double y0, double y1) {
  Area a;
  a.kind = AreaKind::kBuilding;
  a.osm_id = 42;
  a.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return a;
}

TEST(SynthRender, BuildingTopEdgeAtTheProjectedRow) {
  // 12 m high from height=* and from building:levels=4 x 3 m: the front wall at x = 30 m has its
  // top at v = cy - (12 - h) fy / 30 and its sides y = +-5 at u = cx -+ 5 fx / 30.
  Area by_height = box_building(30, 40, -5, 5);
  by_height.height_m = 12.0;
  Area by_levels = box_building(30, 40, -5, 5);
  by_levels.levels = 4;
  const auto e = empty_world();
  const Style s = plain();
  const cv::Mat ref = render(*e, level_pose(), test_camera(), s, 1);
  for (const Area& b : {by_height, by_levels}) {
    const auto w = empty_world({b});
    EXPECT_EQ(w->stats().buildings, 1u);
    const cv::Mat img = render(*w, level_pose(), test_camera(), s, 1);
    const double top = kCy - (12.0 - kH) * kF / 30.0;
    for (int u : {140, 159, 160, 180}) {
      int first = -1;
      for (int v = 0; v < img.rows && first < 0; ++v)
        if (differs(img, ref, v, u)) first = v;
      EXPECT_NEAR(first, std::ceil(top), 1.0) << "column " << u;
    }
    const auto [l, r] = changed_span(img, ref, 100);
    EXPECT_NEAR(l, std::ceil(kCx - 5.0 * kF / 30.0), 1.0);
    EXPECT_NEAR(r, std::floor(kCx + 5.0 * kF / 30.0), 1.0);
  }
  // Without height tags the default height applies.
  WorldOptions o = no_kerbs();
  o.default_building_height_m = 7.5;
  const auto w = World::from_parts(road({{-300, -1000}, {-200, -1000}}, 8.0), {box_building(30, 40, -5, 5)}, {}, o);
  const cv::Mat img = render(*w, level_pose(), test_camera(), s, 1);
  int first = -1;
  for (int v = 0; v < img.rows && first < 0; ++v)
    if (differs(img, ref, v, 160)) first = v;
  EXPECT_NEAR(first, std::ceil(kCy - (7.5 - kH) * kF / 30.0), 1.0);
}

TEST(SynthRender, StylesDifferInStatisticsNotInGeometry) {
  const auto w = road_world(), e = empty_world();
  const CameraModel cam = test_camera();
  std::vector<cv::Scalar> means, sds;
  for (const char* name : {"kitti", "HeavyFogMorning", "WetCloudySunset"}) {
    const Style& s = style(name);
    const cv::Mat img = render(*w, level_pose(), cam, s, 5);
    const cv::Mat ref = render(*e, level_pose(), cam, s, 5);
    for (int v : {135, 150}) expect_road_edges(img, ref, v, name);
    cv::Scalar m, sd;
    cv::meanStdDev(img, m, sd);
    means.push_back(m);
    sds.push_back(sd);
  }
  for (std::size_t i = 0; i < means.size(); ++i)
    for (std::size_t j = i + 1; j < means.size(); ++j) {
      double dmean = 0, dsd = 0;
      for (int k = 0; k < 3; ++k) {
        dmean = std::max(dmean, std::abs(means[i][k] - means[j][k]));
        dsd = std::max(dsd, std::abs(sds[i][k] - sds[j][k]));
      }
      EXPECT_GT(dmean + dsd, 10.0) << i << " vs " << j;
    }
  // Fog flattens the image: less variance than the sunny style.
  EXPECT_LT(sds[1][1], sds[0][1]);
}

// The RobotCar collection times are distinct environments: same geometry, different looks.
TEST(SynthRender, RobotCarCollectionTimesDifferInStatistics) {
  const auto w = road_world(), e = empty_world();
  const CameraModel cam = test_camera();
  std::vector<cv::Scalar> means;
  for (const char* name : {"robotcar", "robotcar-sun", "robotcar-dusk"}) {
    const cv::Mat img = render(*w, level_pose(), cam, style(name), 5);
    const cv::Mat ref = render(*e, level_pose(), cam, style(name), 5);
    for (int v : {135, 150}) expect_road_edges(img, ref, v, name);
    means.push_back(cv::mean(img));
  }
  for (std::size_t i = 0; i < means.size(); ++i)
    for (std::size_t j = i + 1; j < means.size(); ++j) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(means[i][k] - means[j][k]));
      EXPECT_GT(d, 8.0) << i << " vs " << j;
    }
}

TEST(SynthRender, DeterministicForASeedWhateverTheThreads) {
  const auto w = road_world();
  Style s = style("HardRainSunset");
  s.noise_sigma = 3.0;
  const CameraModel cam = test_camera();
  RenderStats st;
  const cv::Mat a = render(*w, level_pose(), cam, s, 11, &st);
  EXPECT_GE(st.rays, static_cast<std::uint64_t>(cam.width * cam.height));
  EXPECT_GT(st.seconds, 0.0);
  const cv::Mat b = render(*w, level_pose(), cam, s, 11);
  cv::Mat one;
  tbb::task_arena(1).execute([&] { one = render(*w, level_pose(), cam, s, 11); });
  cv::Mat single;
  tbb::task_arena(1).execute([&] { single = render(*w, level_pose(), cam, s, 11, RenderOptions{TraceMode::kSingle}); });
  const cv::Mat other = render(*w, level_pose(), cam, s, 12);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a, one, cv::NORM_INF), 0.0);
  {
    cv::Mat d;
    cv::absdiff(a, single, d);
    cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
    const int changed = cv::countNonZero(d > 0);
    // Same rays, same shading; Embree's packet and single-ray kernels may still disagree on a
    // ray that grazes a shared triangle edge: allow 1 pixel in 1000, by a few levels.
    EXPECT_LE(changed, static_cast<int>(d.total() / 1000));
    EXPECT_LE(cv::norm(d, cv::NORM_INF), 16.0);
  }
  EXPECT_GT(cv::norm(a, other, cv::NORM_L1), 0.0);  // the seed drives rain and noise
}

TEST(SynthRender, CameraPoseOfTheMount) {
  // Vehicle at (10, 5) heading north (yaw 90 deg); camera 2 m ahead, 0.5 m left, 1.4 m up.
  const CameraPose p = camera_pose({10, 5, 0}, M_PI / 2, 0, 0, CameraMount{2.0, 0.5, 1.4, 0.0});
  EXPECT_NEAR(p.position.x(), 10 - 0.5, 1e-12);
  EXPECT_NEAR(p.position.y(), 5 + 2.0, 1e-12);
  EXPECT_NEAR(p.position.z(), 1.4, 1e-12);
  // Optical axis (camera z) north, camera x (right) east, camera y (down) down.
  EXPECT_NEAR((p.R_world_camera.col(2) - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((p.R_world_camera.col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((p.R_world_camera.col(1) - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
}

TEST(SynthRender, LaneMarkingsAlongTheWays) {
  // Two-way, 8 m, 99 m long: two edge lines and 3 m dashes every 9 m on the centre line
  // (dashes at 0, 9, ..., 90 m: 11).
  EXPECT_EQ(World::from_parts(road({{0, 0}, {99, 0}}, 8.0), {}, {})->stats().marking_quads, 13u);
  // Two ways joined end to end are one road (no gap at the joint); each way starts its dashes
  // afresh: 0..50 m has 6 dashes, 0..49 m 6, plus two edge lines each.
  {
    RoadGraph g;
    const auto a = g.add_node({0, 0}), b = g.add_node({50, 0}), c = g.add_node({99, 0});
    for (auto [p, q] : {std::pair{a, b}, std::pair{b, c}}) {
      map::Way w;
      w.width_m = 8.0;
      w.cls = map::RoadClass::kResidential;
      w.nodes = {p, q};
      g.add_way(w);
    }
    g.finalize();
    EXPECT_EQ(World::from_parts(std::move(g), {}, {})->stats().marking_quads, 16u);
  }
  // A T junction at (50, 0): markings stop 4 + 1 m before it on every arm. Through road:
  // dashes 0..45 (5) and 55..100 (6: the first clipped to 55..57, the last 99..100), 4 edge
  // lines; side road 5..50: dashes at 9..45 (5) and 2 edge lines.
  {
    RoadGraph g;
    const auto a = g.add_node({0, 0}), b = g.add_node({50, 0}), c = g.add_node({100, 0}), d = g.add_node({50, 50});
    map::Way w;
    w.width_m = 8.0;
    w.cls = map::RoadClass::kResidential;
    w.nodes = {a, b, c};
    g.add_way(w);
    w.nodes = {b, d};
    g.add_way(w);
    g.finalize();
    EXPECT_EQ(World::from_parts(std::move(g), {}, {})->stats().marking_quads, 22u);
  }
  // Narrow: none.
  EXPECT_EQ(World::from_parts(road({{0, 0}, {99, 0}}, 4.0), {}, {})->stats().marking_quads, 0u);
  // One-way, three lanes: two dashed dividers.
  EXPECT_EQ(
      World::from_parts(road({{0, 0}, {99, 0}}, 9.75, map::Direction::kForward, 3), {}, {})->stats().marking_quads,
      2u + 2u * 11u);
}

TEST(SynthRender, OsmAreasOfAHandMadeFile) {
  const auto areas = map::read_osm_areas(kFixtures + "areas.osm", kFrame);
  ASSERT_EQ(areas.buildings.size(), 3u);
  ASSERT_EQ(areas.land.size(), 1u);
  EXPECT_EQ(areas.land[0].kind, AreaKind::kGrass);
  EXPECT_EQ(areas.land[0].osm_id, 204);
  auto project = [&](std::initializer_list<std::pair<double, double>> ll) {
    std::vector<cv::Point2f> pts;
    for (auto [lat, lon] : ll) {
      const Eigen::Vector3d p = kFrame.forward({lat, lon, 0.0});
      pts.push_back({static_cast<float>(p.x()), static_cast<float>(p.y())});
    }
    return pts;
  };
  auto area_of = [](const std::vector<Vec2>& r) {
    std::vector<cv::Point2f> pts;
    for (const auto& p : r) pts.push_back({static_cast<float>(p.x), static_cast<float>(p.y)});
    return cv::contourArea(pts);
  };
  int seen = 0;
  for (const Area& b : areas.buildings) {
    if (b.osm_id == 200) {
      EXPECT_DOUBLE_EQ(b.height_m, 15.0);
      EXPECT_NEAR(area_of(b.outer),
                  cv::contourArea(project({{51.76, -1.262}, {51.76, -1.2618}, {51.7602, -1.2618}, {51.7602, -1.262}})),
                  0.05);  // m^2, float precision
      ++seen;
    } else if (b.osm_id == 201) {
      EXPECT_EQ(b.height_m, 0.0);
      EXPECT_EQ(b.levels, 4.0);
      ++seen;
    } else if (b.osm_id == 300) {
      EXPECT_TRUE(b.from_relation);
      ASSERT_EQ(b.holes.size(), 1u);
      EXPECT_NEAR(
          area_of(b.holes[0]),
          cv::contourArea(project({{51.7612, -1.2627}, {51.7612, -1.2623}, {51.7614, -1.2623}, {51.7614, -1.2627}})),
          0.05);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 3);
  // The courtyard is open: the roof triangles cover outer minus hole.
  const auto w = World::from_parts(road({{0, 0}, {50, 0}}, 6.0), areas.buildings, areas.land);
  EXPECT_EQ(w->stats().buildings, 3u);
  // Walls: 4 + 4 + (4 outer + 4 inner) quads = 2 triangles each; roofs: 2 + 2 + 8 triangles.
  EXPECT_EQ(w->stats().building_triangles, 16u * 2u + 12u);
  EXPECT_EQ(w->stats().land_triangles, 2u);
}

TEST(SynthRender, OxfordSampleAndBrokenFiles) {
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0});
  const auto w = World::from_osm(kOxford, frame);
  const WorldStats& st = w->stats();
  EXPECT_GT(st.buildings, 100u);
  EXPECT_GT(st.road_triangles, 100u);
  EXPECT_GT(st.marking_quads, 100u);
  EXPECT_GT(st.land_triangles, 0u);
  EXPECT_GT(st.kerb_quads, 100u);
  // A frame on the first road, looking along it, at a quarter of the RobotCar size.
  const auto& g = w->graph();
  const Vec2 a = g.nodes[g.ways[0].nodes[0]], b = g.nodes[g.ways[0].nodes[1]];
  const Style& s = style("robotcar");
  const CameraModel cam = scaled(s.camera, 0.25);
  EXPECT_EQ(cam.width, 320);
  EXPECT_EQ(cam.height, 240);
  const cv::Mat img =
      render(*w, camera_pose({a.x, a.y, 0}, std::atan2(b.y - a.y, b.x - a.x), 0, 0, s.mount), cam, s, 3);
  cv::Scalar m, sd;
  cv::meanStdDev(img, m, sd);
  EXPECT_GT(sd[1], 5.0);

  for (const std::string& f : {kFixtures + "truncated.osm", kFixtures + "no_such.osm"}) {
    try {
      World::from_osm(f, frame);
      ADD_FAILURE() << "no error for " << f;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
    }
  }
}

TEST(SynthRender, StylesAndCameras) {
  for (const char* n : {"robotcar", "kitti", "ClearNoon", "WetCloudySunset", "HardRainSunset", "HeavyFogMorning"})
    EXPECT_EQ(style(n).name, n);
  EXPECT_THROW(style("Mars"), UsageError);
  const CameraModel k = style("kitti").camera;
  EXPECT_EQ(k.width, 1242);
  EXPECT_EQ(k.height, 375);
  EXPECT_NEAR(k.fx, 721.5377, 1e-9);
  EXPECT_NEAR(style("kitti").mount.height_m, 1.65, 1e-12);
  const CameraModel r = style("robotcar").camera;
  EXPECT_EQ(r.width, 1280);
  // The RobotCar collection-time variants keep the car's camera and mount.
  for (const char* n : {"robotcar-sun", "robotcar-dusk"}) {
    EXPECT_EQ(style(n).camera.width, r.width);
    EXPECT_DOUBLE_EQ(style(n).camera.fx, r.fx);
    EXPECT_DOUBLE_EQ(style(n).mount.height_m, style("robotcar").mount.height_m);
  }
  EXPECT_NEAR(r.cx, 643.788025, 1e-9);
  // CARLA: fx = w / (2 tan(fov / 2)); 90 degrees gives w / 2.
  const CameraModel c = camera_from_fov(800, 600, 90.0);
  EXPECT_NEAR(c.fx, 400.0, 1e-9);
  const CameraModel half = scaled(style("kitti").camera, 0.5);
  EXPECT_EQ(half.width, 621);
  EXPECT_NEAR(half.cx, (609.5593 + 0.5) * 0.5 - 0.5, 1e-9);
}

}  // namespace
}  // namespace dgkit::synth
