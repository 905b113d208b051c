// The RobotCar SDK's files: gps/ins.csv, vo/vo.csv (gt/radar_odometry.csv), the camera
// timestamps, and the SDK's model and extrinsics files.
#include <cmath>
#include <cstdint>

#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/data_files.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert {

namespace {

constexpr const char* kInsColumns[] = {"timestamp",     "ins_status",    "latitude", "longitude", "altitude",
                                       "northing",      "easting",       "down",     "utm_zone",  "velocity_north",
                                       "velocity_east", "velocity_down", "roll",     "pitch",     "yaw"};
constexpr const char* kVoColumns[] = {
    "source_timestamp", "destination_timestamp", "x", "y", "z", "roll", "pitch", "yaw"};

// Splits a CSV row and checks its column count against the header.
template <std::size_t N>
std::vector<std::string_view> row_fields(std::string_view line, const char* const (&)[N], const std::string& file,
                                         std::int64_t n, std::size_t extra = 0) {
  auto f = text::split(line, ',');
  for (auto& x : f) x = text::trim(x);
  if (f.size() != N + extra)
    throw DataError(file, n,
                    "expected " + std::to_string(N + extra) + " comma-separated columns, found " +
                        std::to_string(f.size()) + (f.size() < N + extra ? " (truncated row?)" : ""));
  return f;
}

template <std::size_t N>
void check_header(std::string_view line, const char* const (&columns)[N], const std::string& file,
                  std::size_t extra_allowed = 0) {
  auto f = text::split(line, ',');
  bool ok = f.size() >= N && f.size() <= N + extra_allowed;
  for (std::size_t i = 0; ok && i < N; ++i) ok = text::trim(f[i]) == columns[i];
  if (!ok) {
    std::string want;
    for (std::size_t i = 0; i < N; ++i) want += (i ? "," : "") + std::string(columns[i]);
    throw DataError(file, 1, "expected the header '" + want + "', got '" + std::string(line) + "'");
  }
}

std::int64_t stamp_field(std::string_view tok, const char* column, const std::string& file, std::int64_t n) {
  std::int64_t v;
  // Integer parse only (some files zero-pad the stamps): never through a float.
  // At most INT64_MAX / 1000: the stamps become nanoseconds (year 2262).
  if (!text::parse_int64(tok, v) || v < 0 || v > INT64_MAX / 1000)
    throw DataError(file, n,
                    std::string("column '") + column + "': expected UNIX microseconds (a non-negative integer up to " +
                        std::to_string(INT64_MAX / 1000) + "), got '" + std::string(tok) + "'");
  return v;
}

double number_field(std::string_view tok, const char* column, const std::string& file, std::int64_t n) {
  double v;
  if (!text::parse_double(tok, v) || !std::isfinite(v))
    throw DataError(file, n,
                    std::string("column '") + column + "': expected a finite number, got '" + std::string(tok) + "'");
  return v;
}

}  // namespace

std::vector<InsRow> read_robotcar_ins(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<InsRow> out;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (n == 1) return check_header(line, kInsColumns, file);
    if (text::trim(line).empty()) return;
    const auto f = row_fields(line, kInsColumns, file, n);
    InsRow r;
    r.line = n;
    r.t_us = stamp_field(f[0], kInsColumns[0], file, n);
    r.status = std::string(f[1]);
    r.lat = number_field(f[2], kInsColumns[2], file, n);
    r.lon = number_field(f[3], kInsColumns[3], file, n);
    r.alt = number_field(f[4], kInsColumns[4], file, n);
    r.vn = number_field(f[9], kInsColumns[9], file, n);
    r.ve = number_field(f[10], kInsColumns[10], file, n);
    r.vd = number_field(f[11], kInsColumns[11], file, n);
    r.roll = number_field(f[12], kInsColumns[12], file, n);
    r.pitch = number_field(f[13], kInsColumns[13], file, n);
    r.yaw = number_field(f[14], kInsColumns[14], file, n);
    if (std::abs(r.lat) > 90.0 || std::abs(r.lon) > 180.0)
      throw DataError(file, n, "latitude/longitude outside the WGS84 range (degrees expected)");
    out.push_back(std::move(r));
  });
  if (body.empty()) throw DataError(file, 0, "empty file (expected a header line)");
  return out;
}

std::vector<VoRow> read_robotcar_vo(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<VoRow> out;
  // gt/radar_odometry.csv appends source_radar_timestamp, destination_radar_timestamp: the
  // header decides how many columns every row has.
  std::size_t extra = 0;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (n == 1) {
      check_header(line, kVoColumns, file, 2);
      extra = text::split(line, ',').size() - std::size(kVoColumns);
      return;
    }
    if (text::trim(line).empty()) return;
    const auto f = row_fields(line, kVoColumns, file, n, extra);
    VoRow r;
    r.line = n;
    r.source_us = stamp_field(f[0], kVoColumns[0], file, n);
    r.destination_us = stamp_field(f[1], kVoColumns[1], file, n);
    r.x = number_field(f[2], kVoColumns[2], file, n);
    r.y = number_field(f[3], kVoColumns[3], file, n);
    r.z = number_field(f[4], kVoColumns[4], file, n);
    r.roll = number_field(f[5], kVoColumns[5], file, n);
    r.pitch = number_field(f[6], kVoColumns[6], file, n);
    r.yaw = number_field(f[7], kVoColumns[7], file, n);
    out.push_back(r);
  });
  if (body.empty()) throw DataError(file, 0, "empty file (expected a header line)");
  return out;
}

std::vector<CameraStamp> read_robotcar_timestamps(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<CameraStamp> out;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (text::trim(line).empty()) return;
    const auto tok = text::split_ws(line);
    if (tok.size() != 2)
      throw DataError(file, n, "expected 'TIMESTAMP CHUNK', found " + std::to_string(tok.size()) + " fields");
    CameraStamp s;
    s.line = n;
    s.token = std::string(tok[0]);
    s.t_us = stamp_field(tok[0], "timestamp", file, n);
    if (!text::parse_int64(tok[1], s.chunk) || s.chunk < 0)
      throw DataError(file, n, "chunk: expected a non-negative integer, got '" + std::string(tok[1]) + "'");
    out.push_back(std::move(s));
  });
  return out;
}

CameraModel read_robotcar_model(const fs::path& path, int width, int height) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<std::vector<double>> rows;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (text::trim(line).empty()) return;
    std::vector<double> v;
    for (auto t : text::split_ws(line)) v.push_back(number_field(t, "value", file, n));
    const std::size_t want = 4;
    if (v.size() != want) throw DataError(file, n, "expected 4 numbers, found " + std::to_string(v.size()));
    rows.push_back(std::move(v));
  });
  if (rows.size() != 5)
    throw DataError(
        file, 0, "expected 5 lines (fx fy cx cy, then the 4x4 G_camera_image), found " + std::to_string(rows.size()));
  CameraModel c;
  c.fx = rows[0][0];
  c.fy = rows[0][1];
  c.cx = rows[0][2];
  c.cy = rows[0][3];
  c.width = width;
  c.height = height;
  c.source = "robotcar:" + path.stem().string();
  if (c.fx <= 0 || c.fy <= 0) throw DataError(file, 1, "focal lengths must be positive");
  return c;
}

Eigen::Matrix4d read_robotcar_extrinsics(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  const auto tok = text::split_ws(body);
  if (tok.size() != 6)
    throw DataError(file, 1, "expected 'x y z roll pitch yaw', found " + std::to_string(tok.size()) + " values");
  double v[6];
  for (int i = 0; i < 6; ++i) v[i] = number_field(tok[static_cast<std::size_t>(i)], "value", file, 1);
  return robotcar_sdk_transform(v[0], v[1], v[2], v[3], v[4], v[5]);
}

Eigen::Matrix4d robotcar_sdk_transform(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
  G.topLeftCorner<3, 3>() = quat_from_rpy(roll, pitch, yaw).toRotationMatrix();  // Rz(yaw) Ry(pitch) Rx(roll)
  G.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
  return G;
}

fs::path robotcar_default_models() { return find_data("robotcar/models", DGKIT_CONVERT_DATA_DIR); }
fs::path robotcar_default_extrinsics() { return find_data("robotcar/extrinsics", DGKIT_CONVERT_DATA_DIR); }

}  // namespace dgkit::convert
