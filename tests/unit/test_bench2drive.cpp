// Bench2Drive reader: clips written here in the format of Bench2Drive's docs/anno.md (gzip JSON
// per frame, CARLA world coordinates, compass theta, the ego box's world2ego), poses compared
// with dgkit poses worked out here from CARLA's conventions, and the findings and failures.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dgkit/convert/bench2drive.hpp"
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

constexpr double kDeg = std::numbers::pi / 180.0;

// Known ego track in CARLA world coordinates: location (m), rotation (pitch, roll, yaw) in
// degrees, the order Bench2Drive writes them.
struct Truth {
  Eigen::Vector3d loc;
  double pitch, roll, yaw;
};
Truth truth(double t) { return {{20.0 + 5.0 * t, -30.0 + 1.5 * t * t, 0.4}, 2.0, -1.0, 15.0 + 20.0 * t}; }

// carla.Transform.get_matrix() (Unreal's FRotationMatrix with the location): world from body.
Eigen::Matrix4d carla_transform(const Truth& c) {
  const double p = c.pitch * kDeg, r = c.roll * kDeg, y = c.yaw * kDeg;
  const double cp = std::cos(p), sp = std::sin(p), cr = std::cos(r), sr = std::sin(r), cy = std::cos(y),
               sy = std::sin(y);
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() << cp * cy, cy * sp * sr - sy * cr, -cy * sp * cr - sy * sr,  //
      cp * sy, sy * sp * sr + cy * cr, -sy * sp * cr + cy * sr,                         //
      sp, -cp * sr, cp * cr;
  M.topRightCorner<3, 1>() = c.loc;
  return M;
}

json rows(const Eigen::MatrixXd& m) {
  json a = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int k = 0; k < m.cols(); ++k) row.push_back(m(r, k));
    a.push_back(row);
  }
  return a;
}

// One annotation as data_collect.py writes it (the keys dgkit reads and a few it ignores).
json annotation(double t, double speed) {
  const Truth c = truth(t);
  const Eigen::Matrix4d M = carla_transform(c);
  Eigen::Matrix3d K;
  K << 560.0, 0, 800.0, 0, 560.0, 450.0, 0, 0, 1;
  Eigen::Matrix4d cam2ego = Eigen::Matrix4d::Identity();
  cam2ego.topRightCorner<3, 1>() = Eigen::Vector3d(0.8, 0.0, 1.6);
  json ego{{"class", "ego_vehicle"},
           {"id", "1"},
           {"location", {c.loc.x(), c.loc.y(), c.loc.z()}},
           {"rotation", {c.pitch, c.roll, c.yaw}},
           {"speed", speed},
           {"world2ego", rows(M.inverse())}};
  json cam{{"intrinsic", rows(K)},
           {"cam2ego", rows(cam2ego)},
           {"fov", 2 * std::atan(800.0 / 560.0) / kDeg},
           {"image_size_x", 1600},
           {"image_size_y", 900}};
  return {{"x", c.loc.x()},
          {"y", c.loc.y()},
          {"theta", c.yaw * kDeg + std::numbers::pi / 2},  // compass: 0 = north = -y, clockwise
          {"speed", speed},
          {"throttle", 0.5},
          {"command_near", 4},
          {"weather", {{"cloudiness", 5.0}}},
          {"bounding_boxes",
           {{{"class", "vehicle"}, {"id", "9"}, {"world2vehicle", rows(Eigen::Matrix4d::Identity())}}, ego}},
          {"sensors", {{"CAM_FRONT", cam}}}};
}

void write_gz(const fs::path& f, const std::string& text) {
  gzFile g = gzopen(f.string().c_str(), "wb");
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
}

// A clip of n frames at 10 Hz; edit(i, anno) may change a frame before it is written.
fs::path write_clip(const fs::path& root, const std::string& name, int n,
                    const std::function<void(int, json&)>& edit = {}) {
  const fs::path clip = root / name;
  fs::create_directories(clip / "anno");
  fs::create_directories(clip / "camera" / "rgb_front");
  for (int i = 0; i < n; ++i) {
    json a = annotation(i * 0.1, 6.0);
    if (edit) edit(i, a);
    char stem[16];
    std::snprintf(stem, sizeof stem, "%05d", i);
    write_gz(clip / "anno" / (std::string(stem) + ".json.gz"), a.dump(4));
    std::ofstream(clip / "camera" / "rgb_front" / (std::string(stem) + ".jpg")) << "not read in reference mode";
  }
  return clip;
}

Dataset convert_clip(const fs::path& clip, const Bench2DriveOptions& o, const fs::path& out) {
  ConvertOptions co;
  co.images = "reference";
  dgkit::convert::convert({Bench2DriveReader(o).read(clip)}, "bench2drive", out, co, R"({"options":{}})");
  return read_dataset(out);
}

std::string error_of(const fs::path& clip, const Bench2DriveOptions& o = {}) {
  try {
    (void)Bench2DriveReader(o).read(clip);
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Bench2Drive, ClipNamesOfBothLayouts) {
  const auto a = parse_bench2drive_clip("/d/AccidentTwoWays_Town12_Route1444_Weather9");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->scenario, "AccidentTwoWays");
  EXPECT_EQ(a->town, "Town12");
  EXPECT_EQ(a->route, "Route1444");
  EXPECT_EQ(a->weather, "Weather9");
  const auto b = parse_bench2drive_clip("/d/ParkingExit/Town10HD_weather3_route7/");  // docs/anno.md's tree
  ASSERT_TRUE(b);
  EXPECT_EQ(b->scenario, "ParkingExit");
  EXPECT_EQ(b->town, "Town10HD");
  EXPECT_EQ(b->weather, "Weather3");
  EXPECT_FALSE(parse_bench2drive_clip("/d/some_clip"));
}

// Anno mode: position (x, -y, z) and yaw = pi/2 - theta = -CARLA yaw, worked out here from the
// CARLA conventions; box mode: the full attitude S R S of the actor transform.
TEST(Bench2Drive, PosesFollowTheCarlaRule) {
  const fs::path root = test::temp_dir("b2d-pose");
  const fs::path clip = write_clip(root, "Scenario_Town01_Route1_Weather2", 30);
  for (const B2dPose mode : {B2dPose::kAnno, B2dPose::kBox}) {
    Bench2DriveOptions o;
    o.pose = mode;
    const Dataset ds = convert_clip(clip, o, root / ("ds" + std::string(kB2dPoseNames.name(mode))));
    ASSERT_EQ(ds.sequences.size(), 1u);
    EXPECT_EQ(ds.sequences[0].info.env, "Weather2");
    EXPECT_EQ(ds.manifest.qa.size(), 0u);
    const auto& fr = ds.sequences[0].frames;
    ASSERT_EQ(fr.size(), 30u);
    double pos = 0, ang = 0;
    for (const Frame& f : fr) {
      const double t = static_cast<double>(f.t_ns) * 1e-9;
      const Truth c = truth(t);
      pos = std::max(pos, (f.p - Eigen::Vector3d(c.loc.x(), -c.loc.y(), c.loc.z())).norm());
      if (mode == B2dPose::kAnno) {
        ang = std::max(ang, std::abs(wrap_angle(f.yaw + c.yaw * kDeg)));
        EXPECT_NEAR(f.roll, 0.0, 1e-9);
        EXPECT_LT((f.v - 6.0 * Eigen::Vector3d(std::cos(f.yaw), std::sin(f.yaw), 0)).norm(), 1e-6);
      } else {
        const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
        const Eigen::Quaterniond want(Eigen::Matrix3d(S * carla_transform(c).topLeftCorner<3, 3>() * S));
        ang = std::max(ang, quat_from_rpy(f.roll, f.pitch, f.yaw).angularDistance(want));
      }
    }
    EXPECT_EQ(fr[10].t_ns, 1'000'000'000);  // frame 10 at 10 Hz
    EXPECT_LT(pos, 1e-6);
    EXPECT_LT(ang, 1e-9);
    // The front camera: the annotation's intrinsic, its cam2ego in the source.
    const auto& cam = ds.sequences[0].info.camera;
    ASSERT_TRUE(cam);
    EXPECT_DOUBLE_EQ(cam->fx, 560.0);
    EXPECT_DOUBLE_EQ(cam->cx, 800.0);
    EXPECT_EQ(cam->width, 1600);
    EXPECT_NE(cam->source.find("cam2ego translation 0.8,0,1.6 m"), std::string::npos) << cam->source;
  }
  fs::remove_all(root);
}

TEST(Bench2Drive, EnvironmentByWeatherTownOrScenario) {
  const fs::path root = test::temp_dir("b2d-env");
  const fs::path clip = write_clip(root, "HardBreakRoute_Town05_Route33_Weather21", 2);
  Bench2DriveOptions o;
  EXPECT_EQ(Bench2DriveReader(o).read(clip).env, "Weather21");
  o.env_by = B2dEnvBy::kTown;
  EXPECT_EQ(Bench2DriveReader(o).read(clip).env, "Town05");
  o.env_by = B2dEnvBy::kScenario;
  EXPECT_EQ(Bench2DriveReader(o).read(clip).env, "HardBreakRoute");
  o.env = "night";
  EXPECT_EQ(Bench2DriveReader(o).read(clip).env, "night");
  const fs::path odd = write_clip(root, "clip7", 2);
  EXPECT_NE(error_of(odd).find("give the environment with --env"), std::string::npos);
  o.env.clear();
  o.xodr_dir = root;  // no Town05.xodr there
  EXPECT_NE(error_of(clip, o).find("Town05.xodr': no OpenDRIVE map of Town05 (TownNN.xodr"), std::string::npos)
      << error_of(clip, o);
  fs::remove_all(root);
}

// theta against world2ego, a NaN compass, a null speedometer: findings, not silent fixes.
TEST(Bench2Drive, DisagreementsAreFindings) {
  const fs::path root = test::temp_dir("b2d-qa");
  const fs::path clip = write_clip(root, "S_Town01_Route1_Weather1", 8, [](int i, json& a) {
    if (i == 2) a["theta"] = a["theta"].get<double>() + 5 * kDeg;
    if (i == 4) a["theta"] = nullptr;  // what sanitised NaN reads as
    if (i == 6) a["speed"] = nullptr;  // the speedometer returned None
    if (i == 7) a["x"] = a["x"].get<double>() + 4.0;
  });
  const SourceSequence s = Bench2DriveReader({}).read(clip);
  std::map<std::string, std::int64_t> kinds;
  for (const auto& f : s.qa) kinds[f.kind] = f.index;
  EXPECT_EQ(kinds.size(), 4u);
  EXPECT_EQ(kinds["heading_mismatch"], 2);
  EXPECT_EQ(kinds["nonfinite_theta"], 4);
  EXPECT_EQ(kinds["missing_speed"], 6);
  EXPECT_EQ(kinds["position_mismatch"], 7);
  // The NaN frame took its heading from world2ego: -CARLA yaw.
  EXPECT_NEAR(heading_of(s.poses[4].q_local), -truth(0.4).yaw * kDeg, 1e-6);
  fs::remove_all(root);
}

TEST(Bench2Drive, BrokenInputNamesFileAndKey) {
  const fs::path root = test::temp_dir("b2d-bad");
  const fs::path clip = write_clip(root, "S_Town01_Route1_Weather1", 4, [](int i, json& a) {
    if (i == 1) a["theta"] = "north";
  });
  EXPECT_NE(error_of(clip).find("00001.json.gz': key 'theta': expected a finite number, got \"north\""),
            std::string::npos)
      << error_of(clip);
  write_gz(clip / "anno" / "00001.json.gz", annotation(0.1, 6).dump());
  const std::string whole = read_file(clip / "anno" / "00002.json.gz");
  write_file_atomic(clip / "anno" / "00002.json.gz", whole.substr(0, whole.size() / 2));
  EXPECT_NE(error_of(clip).find("00002.json.gz': not a readable gzip file"), std::string::npos) << error_of(clip);
  write_gz(clip / "anno" / "00002.json.gz", R"({"x": 1, "y": 2, "theta": 0, "speed": 1, "bounding_boxes": [)"
                                            R"({"class": "ego_vehicle", "world2ego": [[1, 0], [0, 1]]}]})");
  EXPECT_NE(error_of(clip).find("key 'bounding_boxes[0].world2ego': expected a 4x4 array"), std::string::npos)
      << error_of(clip);
  fs::remove_all(clip / "anno");
  EXPECT_NE(error_of(clip).find("anno': missing folder"), std::string::npos);
  Bench2DriveOptions o;
  o.fps = -1;
  EXPECT_EQ(o.check(), "fps = -1: expected a positive frame rate");
  fs::remove_all(root);
}
