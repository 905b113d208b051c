// nuScenes reader: tables written here in the form of nuscenes-devkit's schema_nuscenes.md, each
// camera image with its own ego pose (which a key-frame-only reader would miss), the map origins
// against the devkit's own lat/lon formula, and the failures.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dgkit/convert/nuscenes.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::convert;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::int64_t kT0 = 1533151603512404;  // µs

// The ego pose of camera image j (12 Hz): a drive north-east with a zig-zag of 0.5 m and 3 deg
// from image to image, so that poses interpolated from the 2 Hz key frames would be wrong.
struct Pose {
  double x, y, yaw;
};
Pose cam_pose(int j) {
  const double s = j % 2 ? 1.0 : -1.0;
  return {400.0 + 0.6 * j, 1100.0 + 0.4 * j + 0.5 * s, 0.6 + 3.0 * s * std::numbers::pi / 180};
}
std::int64_t cam_time(int j) { return kT0 + j * 83333 + (j % 3) * 1000; }

json quat_z(double yaw) { return {std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)}; }

void write_table(const fs::path& dir, const std::string& name, const json& rows) {
  fs::create_directories(dir);
  std::ofstream(dir / (name + ".json")) << rows.dump(1);
}

// DATAROOT with one scene of `images` CAM_FRONT images (key frame every 6th) and a LIDAR_TOP
// sample_data per key frame whose ego poses are far off (the reader must not take them).
fs::path write_dataroot(const fs::path& root, int images, const std::string& location = "singapore-onenorth") {
  const fs::path v = root / "v1.0-test";
  json sample = json::array(), sd = json::array(), ego = json::array();
  const int keys = (images - 1) / 6 + 1;
  for (int k = 0; k < keys; ++k)
    sample.push_back({{"token", "s" + std::to_string(k)},
                      {"timestamp", cam_time(6 * k)},
                      {"scene_token", "sc"},
                      {"prev", k ? "s" + std::to_string(k - 1) : ""},
                      {"next", k + 1 < keys ? "s" + std::to_string(k + 1) : ""}});
  for (int j = 0; j < images; ++j) {
    const std::string tok = "c" + std::to_string(j);
    const Pose p = cam_pose(j);
    ego.push_back({{"token", "e" + tok},
                   {"timestamp", cam_time(j)},
                   {"translation", {p.x, p.y, 0.0}},
                   {"rotation", quat_z(p.yaw)}});
    const bool key = j % 6 == 0;
    sd.push_back({{"token", tok},
                  {"sample_token", "s" + std::to_string(std::min(keys - 1, (j + 5) / 6))},
                  {"ego_pose_token", "e" + tok},
                  {"calibrated_sensor_token", "cs_cam"},
                  {"timestamp", cam_time(j)},
                  {"fileformat", "jpg"},
                  {"is_key_frame", key},
                  {"width", 1600},
                  {"height", 900},
                  {"filename", std::string(key ? "samples" : "sweeps") + "/CAM_FRONT/" + tok + ".jpg"},
                  {"prev", j ? "c" + std::to_string(j - 1) : ""},
                  {"next", j + 1 < images ? "c" + std::to_string(j + 1) : ""}});
    fs::create_directories(root / (key ? "samples" : "sweeps") / "CAM_FRONT");
    std::ofstream(root / sd.back()["filename"].get<std::string>()) << "not read in reference mode";
  }
  for (int k = 0; k < keys; ++k) {
    ego.push_back({{"token", "el" + std::to_string(k)},
                   {"timestamp", cam_time(6 * k)},
                   {"translation", {-5000.0, 7.0, 0.0}},
                   {"rotation", quat_z(2.0)}});
    sd.push_back({{"token", "l" + std::to_string(k)},
                  {"sample_token", "s" + std::to_string(k)},
                  {"ego_pose_token", "el" + std::to_string(k)},
                  {"calibrated_sensor_token", "cs_lidar"},
                  {"timestamp", cam_time(6 * k)},
                  {"fileformat", "pcd"},
                  {"is_key_frame", true},
                  {"width", 0},
                  {"height", 0},
                  {"filename", "samples/LIDAR_TOP/x.pcd.bin"},
                  {"prev", ""},
                  {"next", ""}});
  }
  json K = {{1266.4, 0.0, 816.3}, {0.0, 1266.4, 491.5}, {0.0, 0.0, 1.0}};
  write_table(v, "sensor",
              {{{"token", "sn_cam"}, {"channel", "CAM_FRONT"}, {"modality", "camera"}},
               {{"token", "sn_lidar"}, {"channel", "LIDAR_TOP"}, {"modality", "lidar"}}});
  write_table(v, "calibrated_sensor",
              {{{"token", "cs_cam"},
                {"sensor_token", "sn_cam"},
                {"translation", {1.7, 0.016, 1.51}},
                {"rotation", {0.5, -0.5, 0.5, -0.5}},
                {"camera_intrinsic", K}},
               {{"token", "cs_lidar"},
                {"sensor_token", "sn_lidar"},
                {"translation", {0.9, 0, 1.8}},
                {"rotation", {1, 0, 0, 0}},
                {"camera_intrinsic", json::array()}}});
  write_table(v, "log",
              {{{"token", "lg"},
                {"logfile", "n015"},
                {"vehicle", "n015"},
                {"date_captured", "2018-07-24"},
                {"location", location}}});
  write_table(v, "scene",
              {{{"token", "sc"},
                {"name", "scene-0061"},
                {"description", "test"},
                {"log_token", "lg"},
                {"nbr_samples", keys},
                {"first_sample_token", "s0"},
                {"last_sample_token", "s" + std::to_string(keys - 1)}}});
  write_table(v, "sample", sample);
  write_table(v, "sample_data", sd);
  write_table(v, "ego_pose", ego);
  return root;
}

NuScenesOptions test_version() {
  NuScenesOptions o;
  o.version = "v1.0-test";
  return o;
}

std::string error_of(const fs::path& root, const NuScenesOptions& o = test_version()) {
  try {
    (void)NuScenesReader(o).read_scenes(root);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

// The devkit's scripts/export_poses.py: a spherical destination point from the map origin.
std::pair<double, double> devkit_latlon(double lat0, double lon0, double x, double y) {
  const double R = 6.378137e6, d = std::hypot(x, y) / R, b = std::atan(x / y), la = lat0 * std::numbers::pi / 180,
               lo = lon0 * std::numbers::pi / 180;
  const double lat = std::asin(std::sin(la) * std::cos(d) + std::cos(la) * std::sin(d) * std::cos(b));
  const double lon =
      lo + std::atan2(std::sin(b) * std::sin(d) * std::cos(la), std::cos(d) - std::sin(la) * std::sin(lat));
  return {lat * 180 / std::numbers::pi, lon * 180 / std::numbers::pi};
}

}  // namespace

TEST(NuScenes, MapOriginsAreTheDevkits) {
  const auto b = nuscenes_map_origin("boston-seaport");
  ASSERT_TRUE(b);
  EXPECT_DOUBLE_EQ(b->lat, 42.336849169438615);
  EXPECT_DOUBLE_EQ(b->lon, -71.05785369873047);
  EXPECT_DOUBLE_EQ(nuscenes_map_origin("singapore-queenstown")->lon, 103.76741409301758);
  EXPECT_TRUE(nuscenes_map_origin("singapore-hollandvillage"));
  EXPECT_FALSE(nuscenes_map_origin("las-vegas"));
  // dgkit's ENU plane at the origin against the devkit's sphere of radius 6378137 m: within
  // 0.7 % of the distance from the origin (the sphere's north-south scale) over 2 km.
  for (const char* loc : {"boston-seaport", "singapore-onenorth"}) {
    const GeoPoint o = *nuscenes_map_origin(loc);
    const LocalFrame map(FrameKind::kEnuWgs84, o);
    const Eigen::Vector3d p(1200.0, 1600.0, 0.0);
    const GeoPoint g = map.reverse(p);
    const auto [lat, lon] = devkit_latlon(o.lat, o.lon, p.x(), p.y());
    const Eigen::Vector3d q = map.forward({lat, lon, g.alt});
    std::printf("%s: ENU vs devkit sphere at 2 km: %.2f m\n", loc, (q - p).head<2>().norm());
    EXPECT_LT((q - p).head<2>().norm(), 0.007 * p.norm());
  }
}

TEST(NuScenes, EachImageHasItsOwnEgoPose) {
  const fs::path root = write_dataroot(test::temp_dir("ns-pose"), 25);
  std::vector<SourceSequence> seqs = NuScenesReader(test_version()).read_scenes(root);
  ASSERT_EQ(seqs.size(), 1u);
  EXPECT_EQ(seqs[0].name, "scene-0061");
  EXPECT_EQ(seqs[0].env, "singapore-onenorth");
  EXPECT_EQ(seqs[0].images.size(), 25u);
  EXPECT_TRUE(seqs[0].qa.empty());
  ConvertOptions co;
  co.images = "reference";
  dgkit::convert::convert(std::move(seqs), "nuscenes", root / "ds", co, R"({"options":{}})");
  const Dataset ds = read_dataset(root / "ds");
  EXPECT_DOUBLE_EQ(ds.manifest.origin.lat, 1.2882100868743724);  // the map origin: dataset x, y = map x, y
  const auto& fr = ds.sequences.at(0).frames;
  ASSERT_EQ(fr.size(), 25u);
  for (int j = 0; j < 25; ++j) {
    const Pose p = cam_pose(j);
    EXPECT_EQ(fr[j].t_ns, cam_time(j) * 1000);
    EXPECT_LT((fr[j].p.head<2>() - Eigen::Vector2d(p.x, p.y)).norm(), 1e-6) << j;
    EXPECT_NEAR(fr[j].yaw, p.yaw, 1e-9) << j;
    EXPECT_EQ(fr[j].image, std::string(j % 6 ? "sweeps" : "samples") + "/CAM_FRONT/c" + std::to_string(j) + ".jpg");
  }
  // Velocity: central differences of the image poses.
  const double dt = static_cast<double>(cam_time(11) - cam_time(9)) * 1e-6;
  EXPECT_NEAR(fr[10].v.x(), (cam_pose(11).x - cam_pose(9).x) / dt, 1e-6);
  const auto& cam = ds.sequences[0].info.camera;
  ASSERT_TRUE(cam);
  EXPECT_DOUBLE_EQ(cam->fx, 1266.4);
  EXPECT_NE(cam->source.find("camera->ego translation 1.7,0.016,1.51 m"), std::string::npos) << cam->source;
  // Key frames only: every 6th image.
  NuScenesOptions o = test_version();
  o.key_frames_only = true;
  EXPECT_EQ(NuScenesReader(o).read_scenes(root).at(0).images.size(), 5u);
  fs::remove_all(root);
}

TEST(NuScenes, ScenesAndLocations) {
  const fs::path root = write_dataroot(test::temp_dir("ns-scenes"), 7);
  NuScenesOptions o = test_version();
  o.scenes = {"scene-9999"};
  EXPECT_NE(error_of(root, o).find("--scene scene-9999: no scene of that name"), std::string::npos);
  o.scenes = {"scene-0061"};
  EXPECT_EQ(NuScenesReader(o).read(root).name, "scene-0061");
  o.scenes.clear();
  o.locations = {"boston-seaport"};
  EXPECT_NE(error_of(root, o).find("no scene of"), std::string::npos);
  write_dataroot(root, 7, "las-vegas");
  EXPECT_NE(error_of(root).find("log.json': record 0 (token 'lg'): key 'location': 'las-vegas' is not one of the four"),
            std::string::npos)
      << error_of(root);
  fs::remove_all(root);
}

TEST(NuScenes, BrokenTablesNameFileAndRecord) {
  const fs::path root = write_dataroot(test::temp_dir("ns-bad"), 7);
  const fs::path v = root / "v1.0-test";
  json ego = json::parse(read_file(v / "ego_pose.json"));
  ego[3]["translation"] = "here";
  write_table(v, "ego_pose", ego);
  EXPECT_NE(error_of(root).find(
                "ego_pose.json': record 3 (token 'ec3'): key 'translation': expected 3 finite numbers, got \"here\""),
            std::string::npos)
      << error_of(root);
  ego[3]["translation"] = {1.0, 2.0, 0.0};
  ego.erase(5);
  write_table(v, "ego_pose", ego);
  EXPECT_NE(
      error_of(root).find(
          "sample_data.json': record 5 (token 'c5'): key 'ego_pose_token': 'ec5' is not a token of ego_pose.json"),
      std::string::npos)
      << error_of(root);
  fs::remove(v / "ego_pose.json");
  EXPECT_NE(error_of(root).find("ego_pose.json': missing table 'ego_pose'"), std::string::npos) << error_of(root);
  std::ofstream(v / "ego_pose.json") << "[{\"token\": \"a\"}, ";
  EXPECT_NE(error_of(root).find("ego_pose.json': not valid JSON"), std::string::npos) << error_of(root);
  NuScenesOptions o = test_version();
  o.version = "../x";
  EXPECT_EQ(o.check(), "version = '../x': expected a folder name such as v1.0-mini");
  fs::remove_all(root);
}
