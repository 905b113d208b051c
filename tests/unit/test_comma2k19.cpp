// comma2k19 reader: a segment written here from the format's public description (NumPy .npy
// bytes laid out by hand, ECEF and the device frame by closed-form geodesy, the video through
// OpenCV's HEVC writer), read back and converted; the .npy reader; the failure modes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "dgkit/convert/comma2k19.hpp"
#include "dgkit/convert/npy.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::convert;
using dgkit::test::temp_dir;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// --- .npy writer, from numpy/lib/format.py's description -----------------------------------
std::string npy_bytes(const std::string& descr, const std::vector<std::int64_t>& shape, const std::string& data,
                      int major = 1) {
  std::string sh = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) sh += (i ? ", " : "") + std::to_string(shape[i]);
  sh += shape.size() == 1 ? ",)" : ")";
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + sh + ", }";
  const std::size_t pre = major == 1 ? 10 : 12;
  while ((pre + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t n = header.size();
  for (std::size_t i = 0; i < (major == 1 ? 2u : 4u); ++i) out += static_cast<char>((n >> (8 * i)) & 0xff);
  return out + header + data;
}

std::string f8_data(const std::vector<double>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

void write_npy(const fs::path& p, const std::vector<std::int64_t>& shape, const std::vector<double>& v) {
  fs::create_directories(p.parent_path());
  write_file_atomic(p, npy_bytes("<f8", shape, f8_data(v)));
}

// --- closed-form WGS84 geodesy (not GeographicLib) ---------------------------------------------
constexpr double kA = 6378137.0, kF = 1 / 298.257223563, kE2 = kF * (2 - kF);

Eigen::Vector3d ecef_of(double lat_deg, double lon_deg, double h) {
  const double p = lat_deg * kDeg, l = lon_deg * kDeg, n = kA / std::sqrt(1 - kE2 * std::sin(p) * std::sin(p));
  return {(n + h) * std::cos(p) * std::cos(l), (n + h) * std::cos(p) * std::sin(l), (n * (1 - kE2) + h) * std::sin(p)};
}
// Columns: east, north, up in ECEF.
Eigen::Matrix3d enu_axes(double lat_deg, double lon_deg) {
  const double p = lat_deg * kDeg, l = lon_deg * kDeg;
  Eigen::Matrix3d m;
  m.col(0) << -std::sin(l), std::cos(l), 0;
  m.col(1) << -std::sin(p) * std::cos(l), -std::sin(p) * std::sin(l), std::cos(p);
  m.col(2) << std::cos(p) * std::cos(l), std::cos(p) * std::sin(l), std::sin(p);
  return m;
}

// A segment of level driving at constant compass heading (deg, clockwise from north) along a
// line of latitude points, the camera mounted mount_yaw right of and mount_pitch below the travel
// direction. Frame k of the video shows k in a band of six black/white blocks.
struct SegmentTruth {
  std::vector<GeoPoint> geo;
  double heading_deg = 0, speed = 0, mount_yaw_deg = 0, mount_pitch_deg = 0;
  std::vector<double> t;
};

void write_video(const fs::path& file, int frames) {
  cv::VideoWriter w(file.string(), cv::VideoWriter::fourcc('h', 'e', 'v', '1'), 20.0, cv::Size(128, 64));
  ASSERT_TRUE(w.isOpened()) << "no HEVC writer in OpenCV's FFmpeg";
  for (int k = 0; k < frames; ++k) {
    cv::Mat img(64, 128, CV_8UC3, cv::Scalar(90, 120, 150));
    for (int b = 0; b < 6; ++b)
      img(cv::Rect(b * 128 / 6, 0, 128 / 6, 16)).setTo(cv::Scalar::all((k >> b & 1) ? 255 : 0));
    w.write(img);
  }
}

int band_number(const cv::Mat& img) {
  int n = 0;
  const int w = img.cols, h = std::max(1, img.rows * 12 / 64);
  for (int b = 0; b < 6; ++b) {
    const cv::Rect r(b * w / 6 + w / 48, 0, w / 6 - w / 24, h);
    if (cv::mean(img(r))[0] > 128) n |= 1 << b;
  }
  return n;
}

fs::path write_segment(const fs::path& root, const SegmentTruth& s, int video_frames) {
  const fs::path dir = root / "Chunk_4" / "99c94dc769b5d96e|2018-07-01--10-00-00" / "7";
  const fs::path gp = dir / "global_pose";
  const auto n = static_cast<std::int64_t>(s.geo.size());
  std::vector<double> pos, quat, vel;
  const double h = s.heading_deg * kDeg, hc = h + s.mount_yaw_deg * kDeg, pc = s.mount_pitch_deg * kDeg;
  for (const GeoPoint& g : s.geo) {
    const Eigen::Matrix3d m = enu_axes(g.lat, g.lon);
    const Eigen::Vector3d p = ecef_of(g.lat, g.lon, g.alt);
    const Eigen::Vector3d fwd(std::sin(hc) * std::cos(pc), std::cos(hc) * std::cos(pc), std::sin(pc));
    const Eigen::Vector3d right(std::cos(hc), -std::sin(hc), 0);
    Eigen::Matrix3d dev;  // device axes (forward, right, down) in ENU
    dev << fwd, right, fwd.cross(right);
    const Eigen::Quaterniond q(m * dev);  // ECEF from device
    const Eigen::Vector3d v = m * Eigen::Vector3d(std::sin(h), std::cos(h), 0) * s.speed;
    pos.insert(pos.end(), {p.x(), p.y(), p.z()});
    quat.insert(quat.end(), {q.w(), q.x(), q.y(), q.z()});
    vel.insert(vel.end(), {v.x(), v.y(), v.z()});
  }
  write_npy(gp / "frame_times", {n}, s.t);
  write_npy(gp / "frame_positions", {n, 3}, pos);
  write_npy(gp / "frame_orientations", {n, 4}, quat);
  write_npy(gp / "frame_velocities", {n, 3}, vel);
  write_video(dir / "video.hevc", video_frames);
  write_file_atomic(root / "camera_intrinsics.txt", "[[110, 0, 64],\n [0, 110, 32],\n [0,   0,   1]]\n");
  return dir;
}

// 30 frames at 20 Hz heading 30 deg (NNE) at 25 m/s near San Carlos, CA.
SegmentTruth truth(int n = 30) {
  SegmentTruth s;
  s.heading_deg = 30;
  s.speed = 25;
  s.mount_yaw_deg = 2.0;
  s.mount_pitch_deg = -1.0;
  const Eigen::Vector3d p0 = ecef_of(37.5, -122.26, 10.0);
  const Eigen::Matrix3d m0 = enu_axes(37.5, -122.26);
  for (int k = 0; k < n; ++k) {
    s.t.push_back(812.5 + 0.05 * k);
    const double d = s.speed * 0.05 * k;
    const Eigen::Vector3d p = p0 + m0 * Eigen::Vector3d(d * std::sin(30 * kDeg), d * std::cos(30 * kDeg), 0);
    // geodetic of p by Bowring's iteration
    const double r = std::hypot(p.x(), p.y());
    double lat = std::atan2(p.z(), r * (1 - kE2)), alt = 0;
    for (int i = 0; i < 8; ++i) {
      const double nn = kA / std::sqrt(1 - kE2 * std::sin(lat) * std::sin(lat));
      alt = r / std::cos(lat) - nn;
      lat = std::atan2(p.z(), r * (1 - kE2 * nn / (nn + alt)));
    }
    s.geo.push_back({lat / kDeg, std::atan2(p.y(), p.x()) / kDeg, alt});
  }
  return s;
}

}  // namespace

TEST(Npy, ReadsTheDtypesAndVersionsNumPyWrites) {
  const fs::path dir = temp_dir("npy");
  write_file_atomic(dir / "a", npy_bytes("<f8", {2, 2}, f8_data({1.5, -2, 3, 4e10})));
  const std::vector<float> f{0.25f, 8.0f};
  write_file_atomic(dir / "b", npy_bytes("<f4", {2}, std::string(reinterpret_cast<const char*>(f.data()), 8), 2));
  const std::vector<std::int64_t> i{-7, 1LL << 40};
  write_file_atomic(dir / "c", npy_bytes("<i8", {2, 1}, std::string(reinterpret_cast<const char*>(i.data()), 16), 3));
  const NpyArray a = read_npy(dir / "a"), b = read_npy(dir / "b"), c = read_npy(dir / "c");
  EXPECT_EQ(a.shape_text(), "(2, 2)");
  EXPECT_EQ(a.values, (std::vector<double>{1.5, -2, 3, 4e10}));
  EXPECT_EQ(b.shape_text(), "(2,)");
  EXPECT_EQ(b.values, (std::vector<double>{0.25, 8.0}));
  EXPECT_EQ(c.values, (std::vector<double>{-7, 1099511627776.0}));
  EXPECT_EQ(c.row_size(), 1);
  fs::remove_all(dir);
}

TEST(Npy, TruncatedOrForeignFilesAreErrorsNamingTheFile) {
  const fs::path dir = temp_dir("npy-bad");
  const std::string full = npy_bytes("<f8", {4, 3}, f8_data(std::vector<double>(12, 1.0)));
  write_file_atomic(dir / "short", full.substr(0, full.size() - 5));
  std::string fortran = npy_bytes("<f8", {2}, f8_data({1, 2}));
  fortran.replace(fortran.find("False"), 5, "True ");
  write_file_atomic(dir / "fortran", fortran);
  write_file_atomic(dir / "u1", npy_bytes("|u1", {2}, "ab"));
  write_file_atomic(dir / "text", "1.0 2.0\n");
  const auto message = [&](const char* name) {
    try {
      read_npy(dir / name);
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("short").find("truncated: shape (4, 3) of <f8 needs 96 bytes after the header, found 91"),
            std::string::npos);
  EXPECT_NE(message("u1").find("dtype '|u1'"), std::string::npos);
  EXPECT_NE(message("text").find("no \\x93NUMPY magic"), std::string::npos);
  EXPECT_NE(message("missing").find("missing file"), std::string::npos);
  EXPECT_NE(message("fortran").find("Fortran order"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Comma2k19, SegmentPathsGiveNamesAndEnvironments) {
  const auto rav4 = parse_comma2k19_segment("/d/Chunk_2/b0c9d2329ad1606b|2018-08-02--08-34-47/40/");
  EXPECT_EQ(rav4.sequence_name(), "b0c9d2329ad1606b_2018-08-02--08-34-47_40");
  EXPECT_EQ(rav4.chunk, 2);
  EXPECT_EQ(comma2k19_env(rav4, Comma2k19EnvBy::kCar), "rav4");
  EXPECT_EQ(comma2k19_env(rav4, Comma2k19EnvBy::kChunk), "chunk2");
  // utils/unzip_msft_fs.py's '_' for '|'; an archive unpacked into a folder of its own name
  const auto civic = parse_comma2k19_segment("/d/Chunk_10/Chunk_10/99c94dc769b5d96e_2018-05-01--08-13-53/3");
  EXPECT_EQ(civic.dongle, kComma2k19CivicDongle);
  EXPECT_EQ(civic.chunk, 10);
  EXPECT_EQ(comma2k19_env(civic, Comma2k19EnvBy::kCar), "civic");
  const auto other = parse_comma2k19_segment("/x/0123456789abcdef|2020-01-01--00-00-00/0");
  EXPECT_FALSE(other.chunk);
  EXPECT_EQ(comma2k19_env(other, Comma2k19EnvBy::kCar), "0123456789abcdef");
  EXPECT_EQ(comma2k19_env(other, Comma2k19EnvBy::kChunk), "");
  EXPECT_THROW(parse_comma2k19_segment("/d/Chunk_1/b0c9d2329ad1606b|2018-08-02--08-34-47/preview"), DataError);
  EXPECT_THROW(parse_comma2k19_segment("/d/Chunk_1/not-a-route/3"), DataError);
}

TEST(Comma2k19, IntrinsicsFileAsTheRepositoryHasIt) {
  const fs::path dir = temp_dir("c2k-k");
  write_file_atomic(dir / "k.txt", "[[910, 0, 582],\n [0, 910, 437],\n [0,   0,   1]]\n");  // commaai/comma2k19
  const CameraIntrinsics k = read_comma2k19_intrinsics(dir / "k.txt");
  EXPECT_EQ(k.fx, 910);
  EXPECT_EQ(k.fy, 910);
  EXPECT_EQ(k.cx, 582);
  EXPECT_EQ(k.cy, 437);
  const CameraIntrinsics pub = comma2k19_published_intrinsics();
  EXPECT_EQ(pub.width, 1164);  // utils/camera.py FULL_FRAME_SIZE: c = size / 2
  EXPECT_EQ(pub.cx * 2, pub.width);
  write_file_atomic(dir / "bad.txt", "[[910, 0, 582], [0, 910, 437]]");
  EXPECT_THROW(read_comma2k19_intrinsics(dir / "bad.txt"), DataError);
  fs::remove_all(dir);
}

TEST(Comma2k19, PosesAgainstIndependentGeodesyAndTheVehicleHeading) {
  const fs::path root = temp_dir("c2k-pose");
  const SegmentTruth s = truth();
  const fs::path dir = write_segment(root, s, 30);
  const SourceSequence seq = Comma2k19Reader({}).read(dir);
  EXPECT_EQ(seq.name, "99c94dc769b5d96e_2018-07-01--10-00-00_7");
  EXPECT_EQ(seq.env, "civic");
  ASSERT_EQ(seq.poses.size(), 30u);
  ASSERT_EQ(seq.images.size(), 30u);
  EXPECT_TRUE(seq.qa.empty());
  for (std::size_t k = 0; k < 30; ++k) {
    const PoseRecord& r = seq.poses[k];
    EXPECT_EQ(r.t_ns, std::llround(s.t[k] * 1e9));
    EXPECT_NEAR(r.geo.lat, s.geo[k].lat, 1e-10);
    EXPECT_NEAR(r.geo.lon, s.geo[k].lon, 1e-10);
    EXPECT_NEAR(r.geo.alt, s.geo[k].alt, 1e-5);
    // local ENU yaw of the vehicle: 90 - compass heading; level; velocity north-north-east
    const Eigen::Vector3d rpy = rpy_from_quat(r.q_local);
    EXPECT_NEAR(rpy.z(), (90 - s.heading_deg) * kDeg, 1e-9);
    EXPECT_NEAR(rpy.y(), 0, 1e-9);
    EXPECT_NEAR(rpy.x(), 0, 2 * 1.0 * 2.0 * kDeg * kDeg);  // roll about the travel axis: second order
    EXPECT_NEAR((r.v_local - 25 * Eigen::Vector3d(0.5, std::sqrt(3) / 2, 0)).norm(), 0, 1e-6);
    EXPECT_EQ(seq.images[k].t_ns, r.t_ns);
    EXPECT_EQ(seq.images[k].video_frame, static_cast<std::int64_t>(k));
  }
  ASSERT_TRUE(seq.camera);
  EXPECT_EQ(seq.camera->width, 128);
  EXPECT_EQ(seq.camera->fx, 110);
  // Without the mount correction the heading is the camera's: 2 deg right = 2 deg less ENU yaw.
  Comma2k19Options o;
  o.mount = Comma2k19Mount::kNone;
  const SourceSequence cam = Comma2k19Reader(o).read(dir);
  EXPECT_NEAR(heading_of(cam.poses[5].q_local), (90 - 30 - 2) * kDeg, 1e-9);
  fs::remove_all(root);
}

TEST(Comma2k19, VideoFrameKIsStoredAtPoseKAndACountMismatchIsAFinding) {
  const fs::path root = temp_dir("c2k-video");
  const SegmentTruth s = truth(20);
  const fs::path dir = write_segment(root, s, 21);  // one video frame more than poses
  const SourceSequence seq = Comma2k19Reader({}).read(dir);
  ASSERT_EQ(seq.qa.size(), 1u);
  EXPECT_EQ(seq.qa[0].kind, "frame_count");
  EXPECT_NE(seq.qa[0].detail.find("has 21 frames, global_pose/frame_times 20"), std::string::npos) << seq.qa[0].detail;
  EXPECT_EQ(seq.images.size(), 20u);
  ConvertOptions opts;
  opts.width = 128;
  opts.height = 64;
  const fs::path out = root / "ds";
  const ConvertSummary sum = dgkit::convert::convert({seq}, "comma2k19", out, opts, R"({"options":{}})");
  EXPECT_EQ(sum.frames, 20);
  const Dataset ds = read_dataset(out);
  ASSERT_EQ(ds.sequences.size(), 1u);
  for (const Frame& f : ds.sequences[0].frames) {
    const cv::Mat img = cv::imread((out / f.image).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << f.image;
    EXPECT_EQ(band_number(img), f.index) << f.image;
  }
  // A video one frame short: the last pose has no image, nothing shifts.
  write_video(dir / "video.hevc", 19);
  const SourceSequence shorter = Comma2k19Reader({}).read(dir);
  EXPECT_EQ(shorter.images.size(), 19u);
  EXPECT_EQ(shorter.poses.size(), 20u);
  ASSERT_EQ(shorter.qa.size(), 1u);
  EXPECT_NE(shorter.qa[0].detail.find("unpaired pose(s)"), std::string::npos);
  fs::remove_all(root);
}

TEST(Comma2k19, BrokenSegmentsAreErrorsNamingTheFile) {
  const fs::path root = temp_dir("c2k-broken");
  const fs::path dir = write_segment(root, truth(10), 10);
  const auto error = [&] {
    try {
      Comma2k19Reader({}).read(dir);
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  write_npy(dir / "global_pose/frame_orientations", {10, 3}, std::vector<double>(30, 0.5));
  EXPECT_NE(error().find("frame_orientations': array of shape (10, 3): expected (10, 4)"), std::string::npos)
      << error();
  write_npy(dir / "global_pose/frame_orientations", {10, 4}, std::vector<double>(40, 0.9));
  EXPECT_NE(error().find("row 0: quaternion norm 1.8"), std::string::npos) << error();
  write_file_atomic(dir / "video.hevc", std::string());
  fs::remove(dir / "global_pose/frame_times");
  EXPECT_NE(error().find("frame_times': missing file"), std::string::npos) << error();
  fs::remove_all(root);
}

TEST(Comma2k19, EmptyOrUndecodableVideoIsAnError) {
  const fs::path root = temp_dir("c2k-vid-bad");
  const fs::path dir = write_segment(root, truth(10), 10);
  write_file_atomic(dir / "video.hevc", std::string());
  EXPECT_THROW(
      {
        try {
          Comma2k19Reader({}).read(dir);
        } catch (const DataError& e) {
          EXPECT_NE(std::string(e.what()).find("video.hevc': empty video file"), std::string::npos) << e.what();
          throw;
        }
      },
      DataError);
  write_file_atomic(dir / "video.hevc", std::string(5000, '\x5a'));
  EXPECT_THROW(Comma2k19Reader({}).read(dir), DataError);
  fs::remove_all(root);
}

TEST(Comma2k19, ReferenceModeIsRefusedForVideoFrames) {
  const fs::path root = temp_dir("c2k-ref");
  const fs::path dir = write_segment(root, truth(10), 10);
  ConvertOptions opts;
  opts.images = "reference";
  try {
    dgkit::convert::convert({Comma2k19Reader({}).read(dir)}, "comma2k19", root / "ds", opts, R"({"options":{}})");
    ADD_FAILURE() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "images");
    EXPECT_NE(std::string(e.what()).find("which only 'copy' can store"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(root / "ds"));
  fs::remove_all(root);
}
