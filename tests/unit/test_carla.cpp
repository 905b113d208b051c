// CARLA reader: left-handed -> ENU, a recorder fixture writer producing the real binary
// layout with known poses, measurement folders (.json and .json.gz), and the failure modes.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>

#include "dgkit/convert/carla.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "synthetic.hpp"

using namespace dgkit;
using namespace dgkit::convert;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr GeoPoint kGeoref{49.0, 8.0, 0.0};  // Town01's <geoReference>

// Known ego track in CARLA world coordinates (metres, degrees: roll, pitch, yaw).
struct CarlaPose {
  Eigen::Vector3d loc, rot;
};
CarlaPose carla_truth(double t) {
  return {{100.0 + 6.0 * t, 50.0 + 2.0 * t, 0.3 + 0.1 * t}, {1.5, -2.0 + 0.2 * t, 30.0 + 8.0 * t}};
}

// The body axes of an Unreal FRotator as columns in CARLA world coordinates (FRotationMatrix,
// as carla.Transform.get_matrix() writes it) - an independent statement of the convention.
Eigen::Matrix3d unreal_matrix(const Eigen::Vector3d& rot_deg) {
  const double r = rot_deg.x() * kDeg, p = rot_deg.y() * kDeg, y = rot_deg.z() * kDeg;
  const double cr = std::cos(r), sr = std::sin(r), cp = std::cos(p), sp = std::sin(p), cy = std::cos(y),
               sy = std::sin(y);
  Eigen::Matrix3d M;
  M << cp * cy, cy * sp * sr - sy * cr, -cy * sp * cr - sy * sr,  //
      cp * sy, sy * sp * sr + cy * cr, -sy * sp * cr + cy * sr,   //
      sp, -cp * sr, cp * cr;
  return M;
}

// Expected dgkit pose from the Unreal matrix: ENU = (x, -y, z), body y flipped.
Eigen::Quaterniond expected_q(const CarlaPose& c) {
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
  return Eigen::Quaterniond(S * unreal_matrix(c.rot) * S);
}

// --- recorder fixture writer (CarlaRecorder layout, little-endian) ---
struct Writer {
  std::string b;
  template <typename T>
  void put(T v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void fstring(const std::string& s) {
    put<std::uint16_t>(static_cast<std::uint16_t>(s.size()));
    b += s;
  }
  // Appends a packet; returns the offset of its id byte.
  std::size_t packet(std::uint8_t id, const std::string& payload) {
    const std::size_t at = b.size();
    put<std::uint8_t>(id);
    put<std::uint32_t>(static_cast<std::uint32_t>(payload.size()));
    b += payload;
    return at;
  }
};

struct RecorderSpec {
  int frames = 60;
  double dt = 0.05;
  bool unknown_packet = false;
  bool hero = true;
};

std::string make_recorder(const RecorderSpec& spec) {
  Writer w;
  w.put<std::uint16_t>(1);
  w.fstring("CARLA_RECORDER");
  w.put<std::int64_t>(1700000000);
  w.fstring("/Game/Carla/Maps/Town01");
  for (int i = 0; i < spec.frames; ++i) {
    Writer f;
    f.put<std::uint64_t>(static_cast<std::uint64_t>(1000 + i));
    f.put<double>(spec.dt);
    f.put<double>(12.5 + i * spec.dt);
    w.packet(0, f.b);
    if (i == 0) {  // EventAdd: another vehicle (id 7) and the hero (id 24)
      Writer e;
      e.put<std::uint16_t>(2);
      for (std::uint32_t id : {7u, 24u}) {
        e.put<std::uint32_t>(id);
        e.put<std::uint8_t>(1);
        for (int k = 0; k < 6; ++k) e.put<float>(0.0f);
        e.put<std::uint32_t>(id + 100);
        e.fstring("vehicle.lincoln.mkz_2017");
        e.put<std::uint16_t>(2);
        e.put<std::uint8_t>(5);
        e.fstring("color");
        e.fstring("17,37,103");
        e.put<std::uint8_t>(5);
        e.fstring("role_name");
        e.fstring(id == 24 && spec.hero ? "hero" : "autopilot");
      }
      w.packet(2, e.b);
    }
    if (spec.unknown_packet && i == 5) w.packet(200, std::string(13, '\x7f'));
    w.packet(15, std::string(8, '\0'));  // a known packet dgkit does not read (FrameCounter)
    Writer p;
    p.put<std::uint16_t>(2);
    const CarlaPose c = carla_truth(i * spec.dt);
    for (std::uint32_t id : {7u, 24u}) {
      p.put<std::uint32_t>(id);
      const Eigen::Vector3d loc = id == 24 ? Eigen::Vector3d(c.loc * 100.0) : Eigen::Vector3d(1, 2, 3);
      for (int k = 0; k < 3; ++k) p.put<float>(static_cast<float>(loc[k]));  // cm
      for (int k = 0; k < 3; ++k) p.put<float>(static_cast<float>(c.rot[k]));
    }
    w.packet(6, p.b);
    w.packet(1, "");  // FrameEnd
  }
  return w.b;
}

fs::path write_images(const fs::path& dir, int first, int n, const std::string& fmt = "%06d.png") {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, fmt.c_str(), first + i);
    std::ofstream(dir / name) << "not read in reference mode";
  }
  return dir;
}

struct Errors {
  double pos = 0, ang = 0;
  std::int64_t frames = 0;
};

Errors compare(const Dataset& ds, const std::function<double(std::int64_t)>& t_of) {
  Errors e;
  const LocalFrame map(FrameKind::kEnuWgs84, kGeoref);
  for (const Frame& f : ds.sequences.at(0).frames) {
    const CarlaPose c = carla_truth(t_of(f.t_ns));
    const Eigen::Vector3d p(c.loc.x(), -c.loc.y(), c.loc.z());
    e.pos = std::max(e.pos, (f.p - p).norm());
    e.ang = std::max(e.ang, quat_from_rpy(f.roll, f.pitch, f.yaw).angularDistance(expected_q(c)));
    ++e.frames;
  }
  return e;
}

}  // namespace

TEST(Carla, LeftHandedToEnuMatchesTheUnrealMatrix) {
  for (const auto& rot : {Eigen::Vector3d(0, 0, 90), Eigen::Vector3d(3, -7, 200), Eigen::Vector3d(-20, 15, -45)}) {
    const Eigen::Quaterniond a = enu_from_carla_rpy_deg(rot.x(), rot.y(), rot.z());
    EXPECT_LT(a.angularDistance(expected_q({{}, rot})), 1e-12);
    EXPECT_LT(enu_from_carla_matrix(unreal_matrix(rot)).angularDistance(a), 1e-12);
  }
  // CARLA yaw 90 deg points along +y CARLA = south: dgkit yaw -90 deg.
  EXPECT_NEAR(rpy_from_quat(enu_from_carla_rpy_deg(0, 0, 90)).z(), -std::numbers::pi / 2, 1e-12);
  // CARLA pitch up is dgkit pitch negative (nose up).
  EXPECT_GT((enu_from_carla_rpy_deg(0, 10, 0) * Eigen::Vector3d::UnitX()).z(), 0.0);
}

TEST(Carla, RecorderRoundTrip) {
  const fs::path root = test::temp_dir("carla-rec");
  write_file_atomic(root / "run1.log", make_recorder({.unknown_packet = true}));
  CarlaOptions o;
  o.image_dir = write_images(root / "rgb", 1000, 60);
  o.georef = kGeoref;
  SourceSequence s = CarlaReader(o).read(root / "run1.log");
  EXPECT_EQ(s.env, "Town01");
  ASSERT_EQ(s.qa.size(), 1u);
  EXPECT_EQ(s.qa[0].kind, "unknown_packet");
  EXPECT_EQ(s.qa[0].index, 200);
  ConvertOptions co;
  co.images = "reference";
  std::vector<SourceSequence> seqs{std::move(s)};
  dgkit::convert::convert(std::move(seqs), "carla", root / "ds", co, R"({"options":{}})");
  const Dataset ds = read_dataset(root / "ds");
  EXPECT_DOUBLE_EQ(ds.manifest.origin.lat, 49.0);  // the map georeference (origin hint)
  const Errors e = compare(ds, [](std::int64_t t) { return static_cast<double>(t) * 1e-9 - 12.5; });
  EXPECT_EQ(e.frames, 60);
  EXPECT_LT(e.pos, 1e-3);
  EXPECT_LT(e.ang, 1e-6);
  std::printf("recorder: %lld frames, max position error %.3g m, max attitude error %.3g rad (float32 storage)\n",
              static_cast<long long>(e.frames), e.pos, e.ang);
  // Velocity from central differences: the track is linear in position.
  const Frame& mid = ds.sequences[0].frames[30];
  EXPECT_LT((mid.v - Eigen::Vector3d(6.0, -2.0, 0.1)).norm(), 1e-3);
  fs::remove_all(root);
}

TEST(Carla, OptionsCheckNamesTheField) {
  CarlaOptions o;
  EXPECT_EQ(o.check(), "");
  o.fps = 0;
  EXPECT_EQ(o.check(), "fps = 0: expected a positive frame rate");
  o.fps = 20;
  o.georef = {91, 0, 0};
  EXPECT_EQ(o.check(), "georef = 91,0,0: latitude/longitude out of range");
}

TEST(Carla, RecorderFailureModes) {
  const fs::path root = test::temp_dir("carla-bad");
  CarlaOptions o;
  o.image_dir = write_images(root / "rgb", 1000, 3);
  const auto error_of = [&](const std::string& bytes) -> std::string {
    write_file_atomic(root / "bad.log", bytes);
    try {
      (void)CarlaReader(o).read(root / "bad.log");
    } catch (const DataError& e) {
      EXPECT_EQ(e.file(), (root / "bad.log").string());
      return e.what();
    }
    return "no error";
  };
  std::string good = make_recorder({.frames = 3});
  // Packet size past the end of the file: a Position packet claiming 1000 bytes, 10 present.
  std::string cut = good;
  Writer tail;
  tail.put<std::uint8_t>(6);
  tail.put<std::uint32_t>(1000);
  tail.b += std::string(10, '\0');
  const std::size_t at = cut.size();
  cut += tail.b;
  EXPECT_NE(error_of(cut).find("packet id 6 at byte offset " + std::to_string(at) +
                               ": size 1000 runs past the end of the file"),
            std::string::npos)
      << error_of(cut);
  EXPECT_NE(error_of(good + std::string(3, '\0')).find("truncated packet header at byte offset"), std::string::npos);
  EXPECT_NE(error_of(make_recorder({.frames = 3, .hero = false})).find("no actor with role_name=hero"),
            std::string::npos);
  EXPECT_NE(error_of(std::string("\x01\x00\x05\x00HELLO", 9)).find("not a CARLA recorder file"), std::string::npos);
  EXPECT_NE(error_of(std::string("\x01\x00", 2)).find("recorder header ends early"), std::string::npos);
  // No image folder: a usage error.
  o.image_dir.clear();
  write_file_atomic(root / "ok.log", good);
  EXPECT_THROW((void)CarlaReader(o).read(root / "ok.log"), UsageError);
  fs::remove_all(root);
}

namespace {

void write_gz(const fs::path& f, const std::string& text) {
  gzFile g = gzopen(f.string().c_str(), "wb");
  gzwrite(g, text.data(), static_cast<unsigned>(text.size()));
  gzclose(g);
}

std::string measurement(int i, double fps, bool with_matrix) {
  const CarlaPose c = carla_truth(i / fps);
  std::string s = "{\"speed\": 6.3, \"steer\": 0.01, \"throttle\": 0.5, \"command\": 4";
  if (with_matrix) {
    const Eigen::Matrix3d R = unreal_matrix(c.rot);
    s += ", \"ego_matrix\": [";
    for (int r = 0; r < 4; ++r) {
      s += r ? ", [" : "[";
      for (int k = 0; k < 4; ++k) {
        const double v = r == 3 ? (k == 3 ? 1.0 : 0.0) : k == 3 ? c.loc[r] : R(r, k);
        s += (k ? ", " : "") + text::format_double(v);
      }
      s += "]";
    }
    s += "]";
  } else {
    s += ", \"pos_global\": [" + text::format_double(c.loc.x()) + ", " + text::format_double(c.loc.y()) + "]";
  }
  return s + "}";
}

}  // namespace

TEST(Carla, MeasurementFolderRoundTripJsonAndGzip) {
  const fs::path root = test::temp_dir("carla-json");
  const fs::path route = root / "Town01_route0";
  fs::create_directories(route / "measurements");
  write_images(route / "rgb", 0, 40, "%04d.png");
  for (int i = 0; i < 40; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%04d.json", i);
    if (i % 2)
      write_gz(route / "measurements" / (std::string(name) + ".gz"), measurement(i, 20.0, true));
    else
      write_file_atomic(route / "measurements" / name, measurement(i, 20.0, true));
  }
  CarlaOptions o;
  o.georef = kGeoref;
  std::vector<SourceSequence> seqs{CarlaReader(o).read(route)};
  EXPECT_TRUE(seqs[0].qa.empty());
  EXPECT_EQ(seqs[0].images.size(), 40u);
  ConvertOptions co;
  co.images = "reference";
  dgkit::convert::convert(std::move(seqs), "carla", root / "ds", co, R"({"options":{}})");
  const Dataset ds = read_dataset(root / "ds");
  const Errors e = compare(ds, [](std::int64_t t) { return static_cast<double>(t) * 1e-9; });
  EXPECT_EQ(e.frames, 40);
  EXPECT_LT(e.pos, 1e-3);
  EXPECT_LT(e.ang, 1e-6);
  std::printf("measurements: max position error %.3g m, max attitude error %.3g rad\n", e.pos, e.ang);
  EXPECT_NEAR(ds.sequences[0].frames[3].speed, 6.3, 1e-9);
  fs::remove_all(root);
}

TEST(Carla, MeasurementKeysMissingAndNan) {
  const fs::path root = test::temp_dir("carla-nan");
  const fs::path route = root / "r";
  fs::create_directories(route / "measurements");
  // CARLA 0.8-style: zero values omitted; no ego_matrix: x, y, theta (compass, 0 = north).
  write_file_atomic(route / "measurements" / "0000.json", R"({"x": 10.0, "theta": 0.0})");
  write_file_atomic(route / "measurements" / "0001.json", R"({"y": -3.0, "theta": 1.5707963267948966, "speed": 2})");
  const SourceSequence s = CarlaReader({}).read(route);
  ASSERT_EQ(s.poses.size(), 2u);
  EXPECT_EQ(s.qa.size(), 2u);  // two missing images
  const LocalFrame map(FrameKind::kEnuWgs84, GeoPoint{});
  EXPECT_LT((map.forward(s.poses[0].geo) - Eigen::Vector3d(10, 0, 0)).norm(), 1e-6);
  EXPECT_LT((map.forward(s.poses[1].geo) - Eigen::Vector3d(0, 3, 0)).norm(), 1e-6);
  EXPECT_NEAR(heading_of(s.poses[0].q_local), std::numbers::pi / 2, 1e-9);  // north
  EXPECT_NEAR(heading_of(s.poses[1].q_local), 0.0, 1e-9);                   // east
  // NaN compass (Python's json writes the bare token): a data error naming file and key.
  write_file_atomic(route / "measurements" / "0002.json", R"({"x": 1.0, "theta": NaN})");
  try {
    (void)CarlaReader({}).read(route);
    ADD_FAILURE() << "no error";
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), (route / "measurements" / "0002.json").string());
    EXPECT_NE(std::string(e.what()).find("key 'theta': expected a finite number, got NaN/null"), std::string::npos)
        << e.what();
  }
  write_file_atomic(route / "measurements" / "0002.json", R"({"x": 1.0, )");
  EXPECT_THROW((void)CarlaReader({}).read(route), DataError);
  fs::remove_all(root);
}

TEST(Carla, XodrGeoreference) {
  const GeoPoint g =
      read_xodr_georeference(fs::path(DGKIT_SOURCE_DIR) / "tests" / "fixtures" / "carla" / "Town01.xodr");
  EXPECT_DOUBLE_EQ(g.lat, 49.0);
  EXPECT_DOUBLE_EQ(g.lon, 8.0);
}
