// Round trip through the real conversion: a known trajectory written as a KITTI raw drive
// (geodetic OXTS packets, timestamps, PNGs, calibration) must come back from the dataset.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "dgkit/convert/kitti.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::convert;
namespace fs = std::filesystem;

namespace {

constexpr GeoPoint kOrigin{49.0112128, 8.4228850, 112.8};
constexpr std::int64_t kT0 = ((15243LL * 24 + 11) * 60 + 2) * 60 * 1'000'000'000LL;

std::string stamp(std::int64_t ns) {
  const std::int64_t s = ns / 1'000'000'000, frac = ns % 1'000'000'000;
  char buf[64];
  std::snprintf(buf, sizeof buf, "2011-09-26 %02lld:%02lld:%02lld.%09lld", static_cast<long long>((s / 3600) % 24),
                static_cast<long long>((s / 60) % 60), static_cast<long long>(s % 60), static_cast<long long>(frac));
  return buf;
}

struct Truth {
  test::State state;
  double z;
};

// The known trajectory in the dataset frame (ENU at kOrigin): a 500 m radius left turn at
// 10 m/s, climbing 0.5 m/s, with roll and pitch.
Truth truth(double t) {
  const auto c = test::circle(10.0, 500.0)(t);
  const double r = -0.8, cr = std::cos(r), sr = std::sin(r);  // start heading: 0.8 rad south of east
  return {{3.0 + cr * c.x - sr * c.y, -2.0 + sr * c.x + cr * c.y, c.yaw + r, 0, 0}, 0.5 * t};
}

// Writes <root>/2011_09_26/2011_09_26_drive_0001_sync with n packets at 10 Hz and images at
// the packet times shifted by image_offset_ns.
fs::path write_drive(const fs::path& root, int n, std::int64_t image_offset_ns) {
  const fs::path drive = root / "2011_09_26" / "2011_09_26_drive_0001_sync";
  fs::create_directories(drive / "oxts" / "data");
  fs::create_directories(drive / "image_02" / "data");
  const LocalFrame frame(FrameKind::kEnuWgs84, kOrigin);
  std::ofstream ots(drive / "oxts" / "timestamps.txt"), its(drive / "image_02" / "timestamps.txt");
  for (int i = 0; i < n; ++i) {
    const double t = 0.1 * i;
    const Truth tr = truth(t);
    const Eigen::Vector3d p(tr.state.x, tr.state.y, tr.z);
    const GeoPoint g = frame.reverse(p);
    // Attitude and velocity in the local ENU axes at the point (what an INS reports).
    const Eigen::Matrix3d R = frame.enu_to_frame(g);
    const Eigen::Quaterniond q_frame = quat_from_rpy(0.01, -0.02, tr.state.yaw);
    const Eigen::Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(R.transpose()) * q_frame);
    const double yaw = tr.state.yaw;
    const Eigen::Vector3d v_frame(10.0 * std::cos(yaw), 10.0 * std::sin(yaw), 0.5);
    const Eigen::Vector3d v = R.transpose() * v_frame;
    char name[32];
    std::snprintf(name, sizeof name, "%010d", i);
    std::ofstream pk(drive / "oxts" / "data" / (std::string(name) + ".txt"));
    pk.precision(17);
    pk << g.lat << " " << g.lon << " " << g.alt << " " << rpy.x() << " " << rpy.y() << " " << rpy.z() << " " << v.y()
       << " " << v.x() << " 10 0 " << v.z();
    for (int k = 11; k < 30; ++k) pk << " 0";
    pk << " \n";
    ots << stamp(kT0 + i * 100'000'000LL) << "\n";
    its << stamp(kT0 + i * 100'000'000LL + image_offset_ns) << "\n";
    cv::Mat img(16, 32, CV_8UC3, cv::Scalar(10 + i, 100, 200));
    cv::imwrite((drive / "image_02" / "data" / (std::string(name) + ".png")).string(), img);
  }
  std::ofstream(root / "2011_09_26" / "calib_cam_to_cam.txt")
      << "S_rect_02: 3.200000e+01 1.600000e+01\n"
      << "P_rect_02: 2.0e+01 0 1.55e+01 4.4e+01 0 2.2e+01 7.5 0.2 0 0 1 0.003\n";
  return drive;
}

ConvertOptions small() {
  ConvertOptions o;
  o.width = 16;
  o.height = 8;
  o.origin = kOrigin;
  o.threads = 2;
  return o;
}

}  // namespace

TEST(Pipeline, KnownTrajectoryComesBackThroughRawKittiFiles) {
  const fs::path root = test::temp_dir("roundtrip");
  // Images 50 ms after each packet: every frame pose is interpolated between two packets.
  const fs::path drive = write_drive(root, 40, 50'000'000);
  const auto summary =
      convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", small(), R"({"options":{}})");
  EXPECT_EQ(summary.frames, 39);  // the last image is 50 ms past the last packet: dropped
  ASSERT_EQ(summary.qa.size(), 1u);
  EXPECT_EQ(summary.qa[0].kind, "no_pose");
  const Dataset ds = read_dataset(root / "ds");
  const Sequence& s = ds.sequences.at(0);
  ASSERT_EQ(s.frames.size(), 39u);
  double max_pos = 0, max_ang = 0;
  for (const Frame& f : s.frames) {
    const double t = static_cast<double>(f.t_ns - kT0) * 1e-9;
    const Truth tr = truth(t);
    max_pos = std::max(max_pos, (f.p - Eigen::Vector3d(tr.state.x, tr.state.y, tr.z)).norm());
    max_ang = std::max(
        {max_ang, std::abs(wrap_angle(f.yaw - tr.state.yaw)), std::abs(f.roll - 0.01), std::abs(f.pitch + 0.02)});
    EXPECT_NEAR(f.speed, std::hypot(10.0, 0.5), 1e-5);  // linear blend of a turning vector
  }
  EXPECT_LT(max_pos, 1e-3);  // chord of a 500 m circle over 0.1 s: 0.25 mm
  EXPECT_LT(max_ang, 1e-6);
  // Images resized (INTER_AREA of a flat colour keeps it), intrinsics scaled by 1/2.
  const cv::Mat img = cv::imread((root / "ds" / s.frames[5].image).string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, 16);
  EXPECT_EQ(img.at<cv::Vec3b>(3, 3), cv::Vec3b(15, 100, 200));
  ASSERT_TRUE(s.info.camera.has_value());
  EXPECT_DOUBLE_EQ(s.info.camera->fx, 10.0);
  EXPECT_DOUBLE_EQ(s.info.camera->fy, 11.0);
  EXPECT_DOUBLE_EQ(s.info.camera->cx, (15.5 + 0.5) * 0.5 - 0.5);
  EXPECT_EQ(s.info.camera->width, 16);
  fs::remove_all(root);
}

TEST(Pipeline, ExactPacketTimesNeedNoInterpolation) {
  const fs::path root = test::temp_dir("exact");
  const fs::path drive = write_drive(root, 12, 0);
  convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", small(), R"({"options":{}})");
  const Dataset ds = read_dataset(root / "ds");
  for (const Frame& f : ds.sequences[0].frames) {
    const Truth tr = truth(0.1 * static_cast<double>(f.index));
    EXPECT_LT((f.p - Eigen::Vector3d(tr.state.x, tr.state.y, tr.z)).norm(), 1e-6);
  }
  fs::remove_all(root);
}

// A reader's finding that quotes binary bytes from its file (an INS status field, say) is
// stored escaped: the manifest is valid UTF-8 JSON (nlohmann's writer threw on the raw bytes,
// an internal error after the images were written).
TEST(Pipeline, FindingsQuotingBinaryBytesAreStoredEscaped) {
  const fs::path root = test::temp_dir("pipeline-binary-qa");
  const fs::path drive = write_drive(root, 12, 0);
  SourceSequence seq = KittiReader({}).read(drive);
  seq.qa.push_back({seq.name, "ins_status", 3, std::string("status INS_\xff\x01\x1b[31m")});
  const auto summary = convert::convert({seq}, "kitti", root / "ds", small(), R"({"options":{}})");
  ASSERT_EQ(summary.qa.size(), 1u);
  EXPECT_EQ(summary.qa[0].detail, "status INS_\\xff\\x01\\x1b[31m");
  const Dataset ds = read_dataset(root / "ds", {});
  ASSERT_EQ(ds.manifest.qa.size(), 1u);
  EXPECT_EQ(ds.manifest.qa[0].detail, "status INS_\\xff\\x01\\x1b[31m");
  fs::remove_all(root);
}

TEST(Pipeline, ExtrapolatesOnlyWithinTolerance) {
  const fs::path root = test::temp_dir("extrap");
  const fs::path drive = write_drive(root, 10, 15'000'000);  // last image 15 ms past the last packet
  const auto s = convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", small(), R"({"options":{}})");
  EXPECT_EQ(s.frames, 10);
  EXPECT_TRUE(s.qa.empty());
  const Dataset ds = read_dataset(root / "ds");
  const Frame& last = ds.sequences[0].frames.back();
  const Truth tr = truth(0.915);
  EXPECT_LT((last.p - Eigen::Vector3d(tr.state.x, tr.state.y, tr.z)).norm(), 2e-3);
  fs::remove_all(root);
}

TEST(Pipeline, RerunIsByteIdenticalAndOtherOptionsAreRefused) {
  const fs::path root = test::temp_dir("rerun");
  const fs::path drive = write_drive(root, 8, 0);
  const std::string prov = R"({"options":{"width":16}})";
  convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", small(), prov);
  const std::string m1 = read_file(root / "ds" / kManifestName);
  const std::string f1 = read_file(root / "ds" / kFramesName);
  const auto again = convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", small(), prov);
  EXPECT_EQ(again.images_reused, 8);
  EXPECT_EQ(read_file(root / "ds" / kManifestName), m1);
  EXPECT_EQ(read_file(root / "ds" / kFramesName), f1);
  EXPECT_THROW(
      convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", small(), R"({"options":{"width":17}})"),
      UsageError);
  ConvertOptions ow = small();
  ow.overwrite = true;
  const auto replaced =
      convert::convert({KittiReader({}).read(drive)}, "kitti", root / "ds", ow, R"({"options":{"width":17}})");
  EXPECT_EQ(replaced.images_written, 8);
  fs::remove_all(root);
}

TEST(Pipeline, StreamQaFindsDuplicatesReversalsAndGaps) {
  std::vector<QaFinding> qa;
  const std::vector<std::int64_t> t{0, 100, 200, 200, 150, 300, 400, 900, 1000};
  const std::vector<std::int64_t> records{10, 11, 12, 13, 14, 15, 16, 17, 18};
  const auto kept = check_stream(t, records, "s", "images", 1.5, qa);
  EXPECT_EQ(kept, (std::vector<std::size_t>{0, 1, 2, 5, 6, 7, 8}));
  ASSERT_EQ(qa.size(), 3u);
  EXPECT_EQ(qa[0].kind, "duplicate_time");
  EXPECT_EQ(qa[0].index, 13);
  EXPECT_EQ(qa[1].kind, "non_monotonic_time");
  EXPECT_EQ(qa[2].kind, "gap");
  EXPECT_EQ(qa[2].index, 17);
}

TEST(Pipeline, StreamQaDropsOnlyTheBadStampOfAJump) {
  std::vector<QaFinding> qa;
  // A stamp 10 s into the future at position 2, one into the past at position 6.
  const std::vector<std::int64_t> t{0, 100, 10000, 200, 300, 400, -50, 500};
  const std::vector<std::int64_t> records{1, 2, 3, 4, 5, 6, 7, 8};
  const auto kept = check_stream(t, records, "s", "poses", 1.5, qa);
  EXPECT_EQ(kept, (std::vector<std::size_t>{0, 1, 3, 4, 5, 7}));
  ASSERT_EQ(qa.size(), 2u);
  EXPECT_EQ(qa[0].index, 3);
  EXPECT_EQ(qa[0].detail,
            "poses record 3 at 10000 ns is out of order (after record 2 at 100 ns and "
            "before record 4 at 200 ns); dropped");
  EXPECT_EQ(qa[1].index, 7);
  EXPECT_EQ(qa[1].kind, "non_monotonic_time");
}

// The kept set against an independent computation: every subset of small random streams,
// the largest strictly increasing one, earliest positions first among those as large.
TEST(Pipeline, IncreasingSubsetIsTheLongestAndEarliest) {
  std::uint32_t state = 12345;
  const auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = 1 + next() % 10;
    std::vector<std::int64_t> t(n);
    for (auto& v : t) v = static_cast<std::int64_t>(next() % 6);
    std::vector<std::size_t> best;
    for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
      std::vector<std::size_t> pick;
      bool ok = true;
      for (std::size_t i = 0; i < n && ok; ++i) {
        if (!(mask >> i & 1u)) continue;
        ok = pick.empty() || t[i] > t[pick.back()];
        pick.push_back(i);
      }
      if (ok && (pick.size() > best.size() || (pick.size() == best.size() && pick < best))) best = pick;
    }
    EXPECT_EQ(increasing_subset(t), best) << ::testing::PrintToString(t);
  }
}

TEST(Pipeline, OptionsCheckNamesTheField) {
  ConvertOptions o;
  EXPECT_EQ(o.check(), "");
  o.width = 2;
  EXPECT_EQ(o.check(), "width = 2: expected 8..8192 pixels");
  o = {};
  o.height = 9000;
  EXPECT_EQ(o.check(), "height = 9000: expected 8..8192 pixels");
  o = {};
  o.images = "link";
  EXPECT_EQ(o.check(), "images = 'link': expected 'copy' or 'reference'");
  o = {};
  o.gap_factor = 1.0;
  EXPECT_EQ(o.check(), "gap_factor = 1: expected a number > 1");
  o = {};
  o.max_pose_gap_s = 0;
  EXPECT_EQ(o.check(), "max_pose_gap_s = 0: expected a positive number of seconds");
  o = {};
  o.origin = GeoPoint{95, 8, 0};
  EXPECT_EQ(o.check(), "origin = 95,8,0: latitude/longitude out of range");
}

// The recipe's fields, each once: the JSON keys of existing outputs' recipes (resumption).
TEST(Pipeline, OutputFieldsAreTheRecipeKeys) {
  std::vector<std::string> names;
  ConvertOptions{}.output_fields([&](const char* name, const auto&) { names.emplace_back(name); });
  EXPECT_EQ(names, (std::vector<std::string>{"frame", "origin", "images", "width", "height", "strict", "gap_factor",
                                             "pose_tolerance_s", "max_pose_gap_s"}));
}
