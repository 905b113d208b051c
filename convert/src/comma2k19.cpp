// The comma2k19 reader (docs/source-comma2k19.md): a segment's global_pose/ arrays (npy.hpp) as
// poses of the vehicle in local ENU, and its video.hevc frames (probed here, decoded once by the
// image stage) matched to frame_times by index.
#include "dgkit/convert/comma2k19.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <regex>

#include "dgkit/convert/npy.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "video.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert {

namespace {

constexpr double kMountMinSpeed = 2.0;  // m/s: frames that say where the car is heading
constexpr int kMountMinFrames = 20;     // 1 s at 20 Hz
// dgkit's body axes (x forward, y left, z up) in the device frame (x forward, y right, z down).
const Eigen::Matrix3d kDeviceFromBody = Eigen::Vector3d(1, -1, -1).asDiagonal();

bool is_hex16(const std::string& s) {
  return s.size() == 16 && std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit(c) && !std::isupper(c); });
}

std::optional<int> chunk_number(const std::string& name) {
  static const std::regex re("(?:^|_)chunk_?([0-9]+)$", std::regex::icase);
  std::smatch m;
  if (!std::regex_search(name, m, re)) return std::nullopt;
  std::int64_t n;
  if (!text::parse_int64(m[1].str(), n) || n < 1 || n > 1000) return std::nullopt;
  return static_cast<int>(n);
}

// The car of a chunk as comma2k19's README has it: 1-2 the RAV4, the rest the Civic.
const char* car_of_chunk(int chunk) { return chunk <= 2 ? "rav4" : "civic"; }

const char* car_of_dongle(const std::string& dongle) {
  if (dongle == kComma2k19Rav4Dongle) return "rav4";
  if (dongle == kComma2k19CivicDongle) return "civic";
  return nullptr;
}

}  // namespace

Comma2k19SegmentId parse_comma2k19_segment(const fs::path& dir_in) {
  fs::path dir = dir_in.lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  Comma2k19SegmentId id;
  id.segment = dir.filename().string();
  std::int64_t num;
  if (!text::parse_int64(id.segment, num) || num < 0)
    throw DataError(dir.string(), 0, "not a comma2k19 segment folder: its name is not a segment number");
  const fs::path route = fs::absolute(dir).parent_path();
  const std::string r = route.filename().string();
  id.dongle = r.substr(0, 16);
  if (r.size() < 18 || !is_hex16(id.dongle) || (r[16] != '|' && r[16] != '_'))
    throw DataError(dir.string(), 0,
                    "not a comma2k19 segment folder: its parent '" + r +
                        "' is not DONGLE_ID|ROUTE_TIME (16 hex digits, '|' or '_')");
  id.route_time = r.substr(17);
  if (!text::is_safe_name(id.route_time))
    throw DataError(dir.string(), 0, "route time '" + id.route_time + "' is not usable in a sequence name");
  // Chunk_N holds the routes; an unpacked archive may add one folder level (Chunk_N/Chunk_N/).
  const fs::path up1 = route.parent_path(), up2 = up1.parent_path();
  id.chunk = chunk_number(up1.filename().string());
  if (!id.chunk) id.chunk = chunk_number(up2.filename().string());
  return id;
}

std::string comma2k19_env(const Comma2k19SegmentId& id, Comma2k19EnvBy env_by) {
  if (env_by == Comma2k19EnvBy::kChunk) return id.chunk ? "chunk" + std::to_string(*id.chunk) : std::string();
  const char* car = car_of_dongle(id.dongle);
  return car ? car : id.dongle;
}

CameraIntrinsics read_comma2k19_intrinsics(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw DataError(file.string(), 0, "missing camera intrinsics file");
  std::string body = read_file(file);
  for (char& c : body)
    if (c == '[' || c == ']' || c == ',') c = ' ';
  const auto tokens = text::split_ws(body);
  double k[9];
  const auto bad = [&](const std::string& what) {
    return DataError(file.string(), 0, "expected a 3x3 camera matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]: " + what);
  };
  if (tokens.size() != 9) throw bad(std::to_string(tokens.size()) + " numbers");
  for (int i = 0; i < 9; ++i)
    if (!text::parse_double(tokens[static_cast<std::size_t>(i)], k[i]) || !std::isfinite(k[i]))
      throw bad("entry " + std::to_string(i + 1) + " '" + std::string(tokens[static_cast<std::size_t>(i)]) +
                "' is not a finite number");
  if (!(k[0] > 0) || !(k[4] > 0) || k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    throw bad("fx, fy must be positive, the skew and the last row 0 0 1");
  CameraIntrinsics c;
  c.fx = k[0];
  c.cx = k[2];
  c.fy = k[4];
  c.cy = k[5];
  return c;
}

CameraIntrinsics comma2k19_published_intrinsics() {
  CameraIntrinsics c;
  c.width = 1164;
  c.height = 874;
  c.fx = c.fy = 910.0;
  c.cx = 582.0;
  c.cy = 437.0;
  return c;
}

ReaderInfo Comma2k19Reader::info() const {
  return {"comma2k19", "comma2k19 segments (video.hevc + global_pose/ NumPy arrays)", "docs/source-comma2k19.md"};
}

fs::path Comma2k19Reader::intrinsics_file(const fs::path& segment) const {
  if (!opts_.intrinsics.empty()) return opts_.intrinsics;
  std::error_code ec;
  fs::path p = fs::absolute(segment).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  for (int up = 0; up <= 4 && !p.empty(); ++up, p = p.parent_path()) {
    if (fs::is_regular_file(p / "camera_intrinsics.txt", ec)) return p / "camera_intrinsics.txt";
    if (p == p.parent_path()) break;
  }
  return {};
}

namespace {

// The global_pose arrays of one segment, checked against each other.
struct GlobalPose {
  std::vector<double> t;              // frame_times, s (boot time)
  std::vector<Eigen::Vector3d> p, v;  // ECEF m, m/s
  std::vector<Eigen::Quaterniond> q;  // ECEF from device
};

// An array of `rows` rows (-1: any number, at least one) of `cols` values (0: a 1-D array),
// every value finite; DataError naming the file and the row otherwise.
NpyArray read_rows(const fs::path& file, std::int64_t rows, std::int64_t cols) {
  NpyArray a = read_npy(file);
  const bool rows_ok = !a.shape.empty() && (rows < 0 ? a.shape[0] >= 1 : a.shape[0] == rows);
  const bool ok = rows_ok && (cols == 0 ? a.shape.size() == 1 : a.shape.size() == 2 && a.shape[1] == cols);
  if (!ok) {
    const std::string r = rows < 0 ? "N" : std::to_string(rows);
    const std::string want = cols == 0 ? "(" + r + ",)" : "(" + r + ", " + std::to_string(cols) + ")";
    throw DataError(file.string(), 0,
                    "array of shape " + a.shape_text() + ": expected " + want +
                        (rows < 0 ? std::string(" with N >= 1") : std::string(" (one row per frame_times entry)")));
  }
  for (std::size_t i = 0; i < a.values.size(); ++i)
    if (!std::isfinite(a.values[i]))
      throw DataError(file.string(), 0,
                      "row " + std::to_string(i / static_cast<std::size_t>(std::max<std::int64_t>(cols, 1))) +
                          ": value not finite");
  return a;
}

GlobalPose read_global_pose(const fs::path& dir) {
  const fs::path gp = dir / "global_pose";
  std::error_code ec;
  if (!fs::is_directory(gp, ec))
    throw DataError(gp.string(), 0, "missing folder (expected global_pose/frame_times, frame_positions, ...)");
  const NpyArray t = read_rows(gp / "frame_times", -1, 0);
  const std::int64_t n = t.shape[0];
  const NpyArray p = read_rows(gp / "frame_positions", n, 3);
  const NpyArray q = read_rows(gp / "frame_orientations", n, 4);
  const NpyArray v = read_rows(gp / "frame_velocities", n, 3);
  GlobalPose g;
  g.t = t.values;
  for (std::int64_t i = 0; i < n; ++i) {
    const double* pi = &p.values[static_cast<std::size_t>(3 * i)];
    const double* qi = &q.values[static_cast<std::size_t>(4 * i)];
    const double* vi = &v.values[static_cast<std::size_t>(3 * i)];
    g.p.emplace_back(pi[0], pi[1], pi[2]);
    g.v.emplace_back(vi[0], vi[1], vi[2]);
    const Eigen::Quaterniond qq(qi[0], qi[1], qi[2], qi[3]);  // Hamilton, w first
    if (std::abs(qq.norm() - 1.0) > 1e-3)
      throw DataError((gp / "frame_orientations").string(), 0,
                      "row " + std::to_string(i) + ": quaternion norm " + text::format_double(qq.norm()) +
                          " (expected a unit quaternion w, x, y, z)");
    g.q.push_back(qq.normalized());
    const double r = g.p.back().norm();
    if (r < 6.2e6 || r > 6.5e6)
      throw DataError((gp / "frame_positions").string(), 0,
                      "row " + std::to_string(i) + ": " + text::format_double(r) +
                          " m from the Earth's centre (expected an ECEF position near the surface)");
  }
  return g;
}

// Vehicle body axes (dgkit's x forward, y left, z up) in the device frame: the device frame
// turned in yaw and pitch so that x is the mean direction of travel. nullopt when the car moves
// too little to say.
std::optional<Eigen::Matrix3d> mount_from_velocity(const GlobalPose& g, double& yaw_deg, double& pitch_deg) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < g.v.size(); ++i) {
    if (g.v[i].norm() < kMountMinSpeed) continue;
    sum += g.q[i].conjugate() * g.v[i].normalized();
    ++n;
  }
  if (n < kMountMinFrames || sum.norm() == 0) return std::nullopt;
  const Eigen::Vector3d x = sum.normalized();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(x).normalized();
  Eigen::Matrix3d vehicle;  // columns: vehicle forward, right, down in device axes
  vehicle << x, y, x.cross(y);
  yaw_deg = std::atan2(x.y(), x.x()) * 180.0 / std::numbers::pi;
  pitch_deg = std::atan2(-x.z(), std::hypot(x.x(), x.y())) * 180.0 / std::numbers::pi;
  return vehicle * kDeviceFromBody;
}

}  // namespace

SourceSequence Comma2k19Reader::read(const fs::path& segment) const {
  fs::path dir = segment;
  if (dir.filename().empty()) dir = dir.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw DataError(dir.string(), 0, "comma2k19 segment folder not found");
  const Comma2k19SegmentId id = parse_comma2k19_segment(dir);
  SourceSequence seq;
  seq.name = id.sequence_name();
  seq.source = segment.string();
  seq.image_root = fs::absolute(dir);
  seq.env = opts_.env.empty() ? comma2k19_env(id, opts_.env_by) : opts_.env;
  if (seq.env.empty())
    throw OptionError("env_by", "chunk",
                      "segment '" + dir.string() + "' is in no Chunk_N folder (give its label as env instead)");
  const char* car = car_of_dongle(id.dongle);
  if (car && id.chunk && std::string(car) != car_of_chunk(*id.chunk))
    seq.qa.push_back({seq.name, "car_mismatch", -1,
                      "dongle " + id.dongle + " is the " + car + ", but chunk " + std::to_string(*id.chunk) +
                          " holds the " + car_of_chunk(*id.chunk) + " segments"});

  const GlobalPose g = read_global_pose(dir);
  const fs::path video = dir / "video.hevc";
  const detail::VideoProbe probe = detail::probe_video(video);
  const auto n = static_cast<std::int64_t>(g.t.size());
  if (probe.frames != n)
    seq.qa.push_back({seq.name, "frame_count", -1,
                      video.string() + " has " + std::to_string(probe.frames) + " frames, global_pose/frame_times " +
                          std::to_string(n) + ": frames paired by index from the first; the " +
                          std::to_string(std::abs(probe.frames - n)) + " unpaired " +
                          (probe.frames > n ? "video frame(s)" : "pose(s)") + " at the end left out"});

  const fs::path kfile = intrinsics_file(dir);
  CameraModel cam;
  static_cast<CameraIntrinsics&>(cam) =
      kfile.empty() ? comma2k19_published_intrinsics() : read_comma2k19_intrinsics(kfile);
  cam.width = probe.width;
  cam.height = probe.height;
  cam.source = "comma2k19:" + (kfile.empty() ? std::string("published camera_intrinsics.txt") : kfile.string());

  Eigen::Matrix3d device_from_body = kDeviceFromBody;
  if (opts_.mount == Comma2k19Mount::kVelocity) {
    double yaw = 0, pitch = 0;
    if (const auto m = mount_from_velocity(g, yaw, pitch)) {
      device_from_body = *m;
      cam.source += "; vehicle from device: yaw " + text::format_double(std::round(yaw * 1000) / 1000) +
                    " deg, pitch " + text::format_double(std::round(pitch * 1000) / 1000) + " deg (velocity)";
    } else {
      seq.qa.push_back({seq.name, "mount_unknown", -1,
                        "fewer than " + std::to_string(kMountMinFrames) +
                            " frames faster than 2 m/s: the camera's axes are taken as the vehicle's"});
    }
  }
  seq.camera = cam;

  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();
  for (std::int64_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    PoseRecord r;
    r.t_ns = std::llround(g.t[k] * 1e9);
    r.record = i;
    std::vector<double> m(9);  // row-major: ECEF from local ENU
    earth.Reverse(g.p[k].x(), g.p[k].y(), g.p[k].z(), r.geo.lat, r.geo.lon, r.geo.alt, m);
    const Eigen::Matrix3d enu_from_ecef =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data()).transpose();
    r.q_local = Eigen::Quaterniond(enu_from_ecef * g.q[k].toRotationMatrix() * device_from_body).normalized();
    r.v_local = enu_from_ecef * g.v[k];
    seq.poses.push_back(r);
    if (i < probe.frames) {
      ImageRecord im;
      im.t_ns = r.t_ns;
      im.file = video;
      im.record = i;
      im.video_frame = i;
      seq.images.push_back(im);
    }
  }
  return seq;
}

}  // namespace dgkit::convert
