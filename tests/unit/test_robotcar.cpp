// RobotCar reader: NED -> ENU attitude, CSV parsing and its errors, and round trips through
// the real conversion (known trajectory -> ins.csv / vo.csv / stereo.timestamps -> dataset),
// plus the shared image decoding (Bayer demosaic, LUT, crop) on a known colour pattern.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dgkit/convert/pipeline.hpp"
#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::convert;
namespace fs = std::filesystem;

namespace {

constexpr GeoPoint kOrigin{51.7520, -1.2577, 110.0};  // central Oxford
constexpr std::int64_t kT0us = 1418132462000000;      // 2014-12-09 13:41:02 UTC

const Eigen::Matrix3d kFlip = Eigen::Vector3d(1, -1, -1).asDiagonal();

std::string num(double v) { return text::format_double(v); }

// Known vehicle trajectory in the dataset frame (ENU at kOrigin): straight at constant
// velocity while yawing at a constant rate, with constant roll and pitch, so that linear
// position and slerp interpolation are exact at any time.
struct Truth {
  Eigen::Vector3d p, v;
  Eigen::Quaterniond q;
};
Truth truth(double t) {
  const Eigen::Vector3d v(6.0, 3.0, 0.1);
  return {Eigen::Vector3d(20.0, -10.0, 1.0) + v * t, v, quat_from_rpy(0.01, -0.02, 0.3 + 0.05 * t)};
}

Eigen::Matrix4d se3(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = p;
  return T;
}

struct RunSpec {
  double seconds = 6.0;
  std::int64_t ins_period_us = 20000;  // 50 Hz
  std::int64_t vo_period_us = 62500;   // 16 Hz
  std::int64_t cam_offset_us = 31250;  // images half-way between VO poses
  int image_w = 0, image_h = 0;        // 0: no image files (reference-mode tests)
};

// Writes a run folder <root>/2014-12-09-13-41-02 with the truth trajectory.
fs::path write_run(const fs::path& root, const RunSpec& spec) {
  const fs::path run = root / "2014-12-09-13-41-02";
  fs::create_directories(run / "gps");
  fs::create_directories(run / "vo");
  fs::create_directories(run / "stereo" / "centre");
  const LocalFrame frame(FrameKind::kEnuWgs84, kOrigin);
  const Eigen::Matrix4d G_veh_ins_sdk = read_robotcar_extrinsics(robotcar_default_extrinsics() / "ins.txt");
  const Eigen::Matrix4d G_veh_ins =
      se3(kFlip * G_veh_ins_sdk.topLeftCorner<3, 3>() * kFlip, kFlip * G_veh_ins_sdk.topRightCorner<3, 1>());
  const auto T_veh = [](double t) {
    const Truth tr = truth(t);
    return se3(tr.q.toRotationMatrix(), tr.p);
  };
  const auto n_of = [&](std::int64_t period) {
    return static_cast<int>(spec.seconds * 1e6 / static_cast<double>(period)) + 1;
  };

  std::ofstream ins(run / "gps" / "ins.csv");
  ins << "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,"
         "velocity_north,velocity_east,velocity_down,roll,pitch,yaw\n";
  for (int i = 0; i < n_of(spec.ins_period_us); ++i) {
    const double t = static_cast<double>(i * spec.ins_period_us) * 1e-6;
    const Eigen::Matrix4d T_ins = T_veh(t) * G_veh_ins;
    const GeoPoint g = frame.reverse(T_ins.topRightCorner<3, 1>());
    const Eigen::Matrix3d Et = frame.enu_to_frame(g).transpose();
    const Eigen::Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(Et * T_ins.topLeftCorner<3, 3>()));
    const Eigen::Vector3d v = Et * truth(t).v;
    // dgkit (roll, pitch, yaw) = NED (roll, -pitch, pi/2 - yaw)
    ins << kT0us + i * spec.ins_period_us << ",INS_SOLUTION_GOOD," << num(g.lat) << "," << num(g.lon) << ","
        << num(g.alt) << ",5735000.0,620000.0,-110.0,30U," << num(v.y()) << "," << num(v.x()) << "," << num(-v.z())
        << "," << num(rpy.x()) << "," << num(-rpy.y()) << "," << num(wrap_angle(std::numbers::pi / 2 - rpy.z()))
        << "\n";
  }
  std::ofstream vo(run / "vo" / "vo.csv");
  vo << "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n";
  for (int i = 0; i + 1 < n_of(spec.vo_period_us); ++i) {
    const double ta = static_cast<double>(i * spec.vo_period_us) * 1e-6,
                 tb = static_cast<double>((i + 1) * spec.vo_period_us) * 1e-6;
    const Eigen::Matrix4d rel = T_veh(ta).inverse() * T_veh(tb);  // b in a, dgkit axes
    const Eigen::Matrix3d R = kFlip * rel.topLeftCorner<3, 3>() * kFlip;
    const Eigen::Vector3d p = kFlip * rel.topRightCorner<3, 1>();
    const Eigen::Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(R));
    vo << kT0us + (i + 1) * spec.vo_period_us << "," << kT0us + i * spec.vo_period_us << "," << num(p.x()) << ","
       << num(p.y()) << "," << num(p.z()) << "," << num(rpy.x()) << "," << num(rpy.y()) << "," << num(rpy.z()) << "\n";
  }
  std::ofstream cam(run / "stereo.timestamps");
  for (int i = 0; i + 1 < n_of(spec.vo_period_us); ++i) {
    const std::int64_t ts = kT0us + spec.cam_offset_us + i * spec.vo_period_us;
    cam << ts << " " << 1 + i / 40 << "\n";
    const fs::path f = run / "stereo" / "centre" / (std::to_string(ts) + ".png");
    if (spec.image_w > 0)
      cv::imwrite(f.string(), cv::Mat(spec.image_h, spec.image_w, CV_8UC1, cv::Scalar(128)));
    else
      std::ofstream(f) << "not read in reference mode";
  }
  return run;
}

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return a.angularDistance(b); }

struct RoundTrip {
  double max_pos = 0, max_ang = 0, max_vel = 0;
  std::int64_t frames = 0;
};

RoundTrip round_trip(RobotCarPoses poses, const std::string& tag) {
  const fs::path root = test::temp_dir("robotcar-" + tag);
  const fs::path run = write_run(root, {});
  RobotCarOptions ro;
  ro.poses = poses;
  std::vector<SourceSequence> seqs{RobotCarReader(ro).read(run)};
  EXPECT_TRUE(seqs[0].qa.empty()) << seqs[0].qa.front().kind << ": " << seqs[0].qa.front().detail;
  ConvertOptions co;
  co.origin = kOrigin;
  co.images = "reference";
  dgkit::convert::convert(std::move(seqs), "robotcar", root / "ds", co, R"({"options":{}})");
  const Dataset ds = read_dataset(root / "ds", {.verify_checksums = true, .check_images = true});
  RoundTrip r;
  for (const Frame& f : ds.sequences.at(0).frames) {
    const double t = static_cast<double>(f.t_ns / 1000 - kT0us) * 1e-6;
    const Truth tr = truth(t);
    r.max_pos = std::max(r.max_pos, (f.p - tr.p).norm());
    r.max_ang = std::max(r.max_ang, angle_between(quat_from_rpy(f.roll, f.pitch, f.yaw), tr.q));
    r.max_vel = std::max(r.max_vel, (f.v - tr.v).norm());
    ++r.frames;
  }
  fs::remove_all(root);
  return r;
}

}  // namespace

TEST(RobotCar, NedAttitudeToEnuMatchesTheMatrixProduct) {
  // R_enu_ned (x east <- east component ...) and the body flip FRD <-> FLU.
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  for (const auto& rpy :
       {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(-0.4, 0.3, 2.9), Eigen::Vector3d(0.0, 0.0, -1.7)}) {
    const Eigen::Matrix3d R_ned = quat_from_rpy(rpy.x(), rpy.y(), rpy.z()).toRotationMatrix();
    const Eigen::Matrix3d expected = enu_from_ned * R_ned * kFlip;
    EXPECT_LT((enu_from_ned_rpy(rpy.x(), rpy.y(), rpy.z()).toRotationMatrix() - expected).norm(), 1e-12);
  }
  // NED yaw is clockwise from north; dgkit yaw is counter-clockwise from east.
  EXPECT_NEAR(rpy_from_quat(enu_from_ned_rpy(0, 0, 0)).z(), std::numbers::pi / 2, 1e-12);    // north
  EXPECT_NEAR(rpy_from_quat(enu_from_ned_rpy(0, 0, std::numbers::pi / 2)).z(), 0.0, 1e-12);  // east
  EXPECT_NEAR(rpy_from_quat(enu_from_ned_rpy(0, 0, 0.25)).z(), std::numbers::pi / 2 - 0.25, 1e-12);
  // NED pitch up (nose up) is dgkit pitch negative (dgkit: positive = nose down).
  const Eigen::Vector3d fwd = enu_from_ned_rpy(0, 0.1, 0) * Eigen::Vector3d::UnitX();
  EXPECT_GT(fwd.z(), 0.0);
}

TEST(RobotCar, RoundTripVoPlusIns) {
  const RoundTrip r = round_trip(RobotCarPoses::kVoIns, "voins");
  EXPECT_GT(r.frames, 90);
  EXPECT_LT(r.max_pos, 1e-3);
  EXPECT_LT(r.max_ang, 1e-6);
  EXPECT_LT(r.max_vel, 1e-6);
  std::printf("vo+ins: %lld frames, max position error %.3g m, max attitude error %.3g rad\n",
              static_cast<long long>(r.frames), r.max_pos, r.max_ang);
}

TEST(RobotCar, RoundTripVo) {
  const RoundTrip r = round_trip(RobotCarPoses::kVo, "vo");
  EXPECT_GT(r.frames, 90);
  EXPECT_LT(r.max_pos, 1e-3);
  EXPECT_LT(r.max_ang, 1e-6);
  EXPECT_LT(r.max_vel, 1e-6);
  std::printf("vo: max position error %.3g m, max attitude error %.3g rad\n", r.max_pos, r.max_ang);
}

TEST(RobotCar, RoundTripIns) {
  const RoundTrip r = round_trip(RobotCarPoses::kIns, "ins");
  EXPECT_GT(r.frames, 90);
  EXPECT_LT(r.max_pos, 1e-3);
  EXPECT_LT(r.max_ang, 1e-6);
  EXPECT_LT(r.max_vel, 1e-6);
  std::printf("ins: max position error %.3g m, max attitude error %.3g rad\n", r.max_pos, r.max_ang);
}

TEST(RobotCar, VoGapRestartsTheChainAndIsReported) {
  const fs::path root = test::temp_dir("robotcar-vogap");
  const fs::path run = write_run(root, {});
  // Drop VO row 30: the chain breaks there and the next segment is anchored anew.
  std::string vo = read_file(run / "vo" / "vo.csv");
  std::size_t pos = 0;
  for (int i = 0; i < 31; ++i) pos = vo.find('\n', pos) + 1;
  vo.erase(pos, vo.find('\n', pos) + 1 - pos);
  write_file_atomic(run / "vo" / "vo.csv", vo);
  const SourceSequence s = RobotCarReader({}).read(run);
  ASSERT_EQ(s.qa.size(), 1u);
  EXPECT_EQ(s.qa[0].kind, "vo_gap");
  EXPECT_NE(s.qa[0].detail.find("line 32"), std::string::npos) << s.qa[0].detail;
  fs::remove_all(root);
}

TEST(RobotCar, InsStatusMissingChunkAndZeroPaddedStamps) {
  const fs::path root = test::temp_dir("robotcar-qa");
  const fs::path run = write_run(root, {});
  std::string ins = read_file(run / "gps" / "ins.csv");
  for (int k = 0; k < 3; ++k) {  // rows 10..12 (lines 12..14) not good
    std::size_t pos = 0;
    for (int i = 0; i < 11 + k; ++i) pos = ins.find('\n', pos) + 1;
    pos = ins.find(',', pos) + 1;
    ins.replace(pos, std::string("INS_SOLUTION_GOOD").size(), "INS_ALIGNMENT_COMPLETE");
  }
  write_file_atomic(run / "gps" / "ins.csv", ins);
  // Zero-pad every stamp in stereo.timestamps; remove all images of chunk 2.
  std::string ts = read_file(run / "stereo.timestamps"), padded;
  for (auto line : text::split(ts, '\n')) {
    if (line.empty()) continue;
    const auto tok = text::split_ws(line);
    padded += "000" + std::string(tok[0]) + " " + std::string(tok[1]) + "\n";
    if (tok[1] == "2") fs::remove(run / "stereo" / "centre" / (std::string(tok[0]) + ".png"));
  }
  write_file_atomic(run / "stereo.timestamps", padded);
  const SourceSequence s = RobotCarReader({}).read(run);
  std::vector<std::string> kinds;
  for (const auto& q : s.qa) kinds.push_back(q.kind + ": " + q.detail);
  ASSERT_EQ(s.qa.size(), 2u) << ::testing::PrintToString(kinds);
  EXPECT_EQ(s.qa[0].kind, "ins_status");
  EXPECT_NE(s.qa[0].detail.find("lines 12-14 (3 rows): INS_ALIGNMENT_COMPLETE"), std::string::npos) << s.qa[0].detail;
  EXPECT_EQ(s.qa[1].kind, "missing_chunk");
  EXPECT_EQ(s.qa[1].index, 2);
  EXPECT_EQ(s.images.size(), 56u);  // 96 stamps, chunk 2 held 40 of them
  EXPECT_EQ(s.images.front().t_ns, (kT0us + 31250) * 1000);
  fs::remove_all(root);
}

// An INS row whose stamp jumps ahead in the middle of ins.csv: in every pose mode the row is
// reported with its line and dropped, and the poses stay on the truth (the greedy scan that
// this replaced dropped every row after such a jump, and VO modes said nothing).
TEST(RobotCar, OutOfOrderInsRowIsReportedInEveryPoseMode) {
  for (const RobotCarPoses mode : {RobotCarPoses::kVoIns, RobotCarPoses::kVo, RobotCarPoses::kIns}) {
    const fs::path root = test::temp_dir("robotcar-insorder");
    const fs::path run = write_run(root, {});
    std::string ins = read_file(run / "gps" / "ins.csv");
    std::size_t pos = 0;
    for (int i = 0; i < 100; ++i) pos = ins.find('\n', pos) + 1;  // line 101
    const std::size_t comma = ins.find(',', pos);
    const std::int64_t late = std::stoll(ins.substr(pos, comma - pos)) + 3'000'000;  // 3 s ahead
    ins.replace(pos, comma - pos, std::to_string(late));
    write_file_atomic(run / "gps" / "ins.csv", ins);
    RobotCarOptions ro;
    ro.poses = mode;
    std::vector<SourceSequence> seqs{RobotCarReader(ro).read(run)};
    if (mode == RobotCarPoses::kIns) {
      EXPECT_TRUE(seqs[0].qa.empty());  // the pose stream's QA in the pipeline reports it
    } else {
      ASSERT_EQ(seqs[0].qa.size(), 1u);
      EXPECT_EQ(seqs[0].qa[0].kind, "non_monotonic_time");
      EXPECT_EQ(seqs[0].qa[0].index, 101);
      EXPECT_NE(seqs[0].qa[0].detail.find("ins.csv record 101 at"), std::string::npos) << seqs[0].qa[0].detail;
      EXPECT_NE(seqs[0].qa[0].detail.find("after record 100"), std::string::npos) << seqs[0].qa[0].detail;
    }
    ConvertOptions co;
    co.origin = kOrigin;
    co.images = "reference";
    const auto summary = dgkit::convert::convert(std::move(seqs), "robotcar", root / "ds", co, R"({"options":{}})");
    std::int64_t order_findings = 0;
    for (const auto& q : summary.qa) order_findings += q.kind == "non_monotonic_time";
    EXPECT_EQ(order_findings, 1);
    const Dataset ds = read_dataset(root / "ds", {});
    EXPECT_GT(ds.sequences.at(0).frames.size(), 90u);  // the frames after the jump are kept
    double max_pos = 0;
    for (const Frame& f : ds.sequences.at(0).frames)
      max_pos = std::max(max_pos, (f.p - truth(static_cast<double>(f.t_ns / 1000 - kT0us) * 1e-6).p).norm());
    EXPECT_LT(max_pos, 1e-3);
    fs::remove_all(root);
  }
}

TEST(RobotCar, BrokenRowsNameFileLineAndColumn) {
  const fs::path root = test::temp_dir("robotcar-broken");
  const fs::path run = write_run(root, {.seconds = 1.0});
  const auto expect_error = [&](const fs::path& file, const std::string& text, const std::string& what) {
    const std::string saved = read_file(file);
    write_file_atomic(file, text);
    try {
      (void)RobotCarReader({}).read(run);
      ADD_FAILURE() << "no error for " << what;
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_EQ(e.file(), file.string());
    }
    write_file_atomic(file, saved);
  };
  const std::string ins = read_file(run / "gps" / "ins.csv");
  const std::string ins_header = ins.substr(0, ins.find('\n') + 1);
  const std::string vo_header = "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n";
  expect_error(run / "gps" / "ins.csv", ins_header + "1418132462000000,INS_SOLUTION_GOOD,51.75,-1.25\n",
               "line 2: expected 15 comma-separated columns, found 4 (truncated row?)");
  expect_error(run / "gps" / "ins.csv",
               ins_header + "1418132462000000,INS_SOLUTION_GOOD,51.75,-1.25,110,0,0,0,30U,0,0,0,0,0,nan\n",
               "line 2: column 'yaw': expected a finite number, got 'nan'");
  expect_error(run / "gps" / "ins.csv",
               ins_header + "1418132462.5,INS_SOLUTION_GOOD,51.75,-1.25,110,0,0,0,30U,0,0,0,0,0,0\n",
               "line 2: column 'timestamp': expected UNIX microseconds");
  expect_error(run / "gps" / "ins.csv", "time,status\n", "line 1: expected the header 'timestamp,ins_status,");
  expect_error(run / "vo" / "vo.csv", vo_header + "1418132462062500,1418132462000000,1,0,0,0,0,0,7\n",
               "line 2: expected 8 comma-separated columns, found 9");
  fs::remove_all(root);
}

TEST(RobotCar, PoseModeNamesAndOptionsCheck) {
  RobotCarPoses p = RobotCarPoses::kIns;
  EXPECT_TRUE(kRobotCarPosesNames.parse("vo+ins", p));
  EXPECT_EQ(p, RobotCarPoses::kVoIns);
  EXPECT_FALSE(kRobotCarPosesNames.parse("gps", p));
  EXPECT_EQ(kRobotCarPosesNames.name(RobotCarPoses::kVo), "vo");
  EXPECT_EQ(kRobotCarPosesNames.choices(), "ins, vo or vo+ins");
  RobotCarOptions o;
  EXPECT_EQ(o.check(), "");
  o.camera = "stereo_centre";
  EXPECT_EQ(o.check(),
            "camera = 'stereo_centre': unknown RobotCar camera; expected stereo/centre, stereo/left, "
            "stereo/right, mono_left, mono_right or mono_rear");
  o.camera = "mono_rear";
  o.crop = std::array<int, 4>{0, 200, 1024, 900};
  EXPECT_EQ(o.check(), "crop = 0,200,1024,900: does not fit the 1024x1024 mono_rear image");
  o.crop = std::array<int, 4>{0, 200, 1024, 824};
  EXPECT_EQ(o.check(), "");
}

TEST(RobotCar, ReadsTheSdkModelFiles) {
  const CameraModel c = read_robotcar_model(robotcar_default_models() / "stereo_narrow_left.txt", 1280, 960);
  EXPECT_DOUBLE_EQ(c.fx, 964.828979);
  EXPECT_DOUBLE_EQ(c.cx, 643.788025);
  EXPECT_DOUBLE_EQ(c.cy, 484.407990);
  EXPECT_EQ(c.source, "robotcar:stereo_narrow_left");
  const Eigen::Matrix4d G = read_robotcar_extrinsics(robotcar_default_extrinsics() / "ins.txt");
  EXPECT_DOUBLE_EQ(G(0, 3), -1.7132);
}

// ---- shared image decoding -------------------------------------------------------------

namespace {

// Four colour blocks (BGR) in a 2x2 layout over a w x h image.
cv::Vec3b block_colour(int x, int y, int w, int h) {
  static const cv::Vec3b c[4] = {{30, 90, 200}, {200, 60, 20}, {40, 220, 120}, {250, 250, 10}};
  return c[(y < h / 2 ? 0 : 2) + (x < w / 2 ? 0 : 1)];
}

// Raw sensor image of the blocks through a colour filter array given from the top-left pixel.
cv::Mat mosaic(const std::string& pattern, int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const char ch = pattern[static_cast<std::size_t>((y % 2) * 2 + x % 2)];
      const int idx = ch == 'B' ? 0 : ch == 'G' ? 1 : 2;
      m.at<std::uint8_t>(y, x) = block_colour(x, y, w, h)[idx];
    }
  return m;
}

cv::Mat convert_one(const fs::path& root, const cv::Mat& raw, const ImageDecode& d, int out_w, int out_h,
                    CameraModel* cam_out = nullptr) {
  const fs::path src = root / "raw" / "000001.png";
  fs::create_directories(src.parent_path());
  cv::imwrite(src.string(), raw);
  SourceSequence s;
  s.name = "seq";
  s.env = "test";
  s.source = (root / "raw").string();
  s.image_root = root / "raw";
  PoseRecord p;
  p.geo = kOrigin;
  p.t_ns = 1000;
  s.poses = {p};
  s.images = {{1000, src, 0}};
  CameraModel c;
  c.fx = c.fy = 100;
  c.cx = (raw.cols - 1) / 2.0;
  c.cy = (raw.rows - 1) / 2.0;
  c.width = raw.cols;
  c.height = raw.rows;
  s.camera = c;
  s.decode = d;
  ConvertOptions co;
  co.width = out_w;
  co.height = out_h;
  std::vector<SourceSequence> seqs{s};
  static int calls = 0;
  const fs::path out = root / ("ds" + std::to_string(++calls));
  dgkit::convert::convert(std::move(seqs), "robotcar", out, co, R"({"options":{}})");
  const Dataset ds = read_dataset(out);
  if (cam_out) *cam_out = *ds.sequences.at(0).info.camera;
  return cv::imread(ds.image_path(ds.sequences[0], ds.sequences[0].frames.at(0)).string(), cv::IMREAD_COLOR);
}

// Largest channel difference from the block colours, away from block borders.
int max_colour_error(const cv::Mat& img, int w, int h, int x0 = 0, int y0 = 0, bool mirror = false) {
  int worst = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int sx = mirror ? w - 1 - (x + x0) : x + x0, sy = y + y0;
      if (std::abs(sx - w / 2) < 3 || std::abs(sy - h / 2) < 3 || sx < 2 || sy < 2 || sx > w - 3 || sy > h - 3)
        continue;
      const cv::Vec3b want = block_colour(sx, sy, w, h), got = img.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(int(want[k]) - int(got[k])));
    }
  return worst;
}

ImageDecode dec(const std::string& bayer, std::array<int, 4> crop = {0, 0, 0, 0}, fs::path lut = {}) {
  ImageDecode d;
  d.bayer = bayer;
  d.crop_x = crop[0];
  d.crop_y = crop[1];
  d.crop_w = crop[2];
  d.crop_h = crop[3];
  d.lut = std::move(lut);
  return d;
}

}  // namespace

TEST(ImageDecode, DemosaicRecoversTheColourPattern) {
  const fs::path root = test::temp_dir("demosaic");
  const int w = 40, h = 32;
  for (const std::string pattern : {"GBRG", "RGGB", "BGGR", "GRBG"}) {
    const cv::Mat out = convert_one(root, mosaic(pattern, w, h), dec(pattern), w, h);
    ASSERT_EQ(out.cols, w);
    EXPECT_LE(max_colour_error(out, w, h), 1) << pattern;
  }
  // The wrong pattern does not (guards against a test that passes for any code).
  const cv::Mat wrong = convert_one(root, mosaic("GBRG", w, h), dec("RGGB"), w, h);
  EXPECT_GT(max_colour_error(wrong, w, h), 50);
  fs::remove_all(root);
}

TEST(ImageDecode, CropAndLutAdjustTheCamera) {
  const fs::path root = test::temp_dir("crop");
  const int w = 40, h = 32;
  CameraModel cam;
  const cv::Mat out = convert_one(root, mosaic("GBRG", w, h), dec("GBRG", {4, 6, 30, 20}), 30, 20, &cam);
  EXPECT_LE(max_colour_error(out, w, h, 4, 6), 1);
  EXPECT_DOUBLE_EQ(cam.cx, (w - 1) / 2.0 - 4);
  EXPECT_DOUBLE_EQ(cam.cy, (h - 1) / 2.0 - 6);
  EXPECT_EQ(cam.width, 30);
  // A mirroring LUT (u = w-1-x, v = y) flips the image left-right.
  std::vector<double> lut(2 * w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      lut[static_cast<std::size_t>(y * w + x)] = w - 1 - x;
      lut[static_cast<std::size_t>(w * h + y * w + x)] = y;
    }
  const fs::path lf = root / "lut.bin";
  write_file_atomic(lf, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(lut.data()),
                                                      lut.size() * sizeof(double)));
  const cv::Mat mirrored = convert_one(root, mosaic("GBRG", w, h), dec("GBRG", {0, 0, 0, 0}, lf), w, h);
  EXPECT_LE(max_colour_error(mirrored, w, h, 0, 0, true), 1);
  // A LUT of the wrong size is a data error naming the file.
  write_file_atomic(lf, std::string(16, '\0'));
  EXPECT_THROW(convert_one(root, mosaic("GBRG", w, h), dec("GBRG", {0, 0, 0, 0}, lf), 8, 8), DataError);
  fs::remove_all(root);
}
