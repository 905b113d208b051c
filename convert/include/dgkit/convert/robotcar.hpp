#pragma once
// Oxford RobotCar and Oxford Radar RobotCar runs as downloaded: YYYY-MM-DD-HH-MM-SS/ with
// gps/ins.csv, vo/vo.csv (or gt/radar_odometry.csv), stereo.timestamps and stereo/centre/.
// See docs/source-robotcar.md.
#include <array>
#include <optional>
#include <string>

#include "dgkit/convert/source.hpp"
#include "dgkit/core/enum_table.hpp"

namespace dgkit::convert {

// One row of gps/ins.csv (NovAtel SPAN solution; NED axes, radians).
struct InsRow {
  std::int64_t t_us = 0;                // UNIX microseconds
  std::string status;                   // e.g. INS_SOLUTION_GOOD
  double lat = 0, lon = 0, alt = 0;     // degrees, metres
  double vn = 0, ve = 0, vd = 0;        // m/s
  double roll = 0, pitch = 0, yaw = 0;  // rad, NED: yaw clockwise from north
  std::int64_t line = 0;
};

// One row of vo/vo.csv: the pose of the source frame in the destination frame (vehicle axes
// x forward, y right, z down), chained as the SDK does.
struct VoRow {
  std::int64_t source_us = 0, destination_us = 0;
  double x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  std::int64_t line = 0;
};

struct CameraStamp {
  std::int64_t t_us = 0;
  std::string token;  // the stamp as written (file names use it)
  std::int64_t chunk = 0;
  std::int64_t line = 0;
};

// Parsers; each throws DataError(file, line) naming the column on malformed rows.
std::vector<InsRow> read_robotcar_ins(const std::filesystem::path& file);
std::vector<VoRow> read_robotcar_vo(const std::filesystem::path& file);
std::vector<CameraStamp> read_robotcar_timestamps(const std::filesystem::path& file);
// SDK model file: line 1 "fx fy cx cy", lines 2-5 G_camera_image (checked, not used).
CameraModel read_robotcar_model(const std::filesystem::path& file, int width, int height);
// SDK extrinsics file: one line "x y z roll pitch yaw" -> 4x4 (robotcar_sdk_transform).
Eigen::Matrix4d read_robotcar_extrinsics(const std::filesystem::path& file);
// The SDK's transform of x y z roll pitch yaw, as extrinsics files and VO rows give it: 4x4 with
// R = Rz(yaw) Ry(pitch) Rx(roll), SDK axes (x forward, y right, z down).
Eigen::Matrix4d robotcar_sdk_transform(double x, double y, double z, double roll, double pitch, double yaw);

// Attitude of a NED roll/pitch/yaw (body x forward, y right, z down) as a dgkit attitude
// (ENU, body x forward, y left, z up): Rz(pi/2 - yaw) Ry(-pitch) Rx(roll).
Eigen::Quaterniond enu_from_ned_rpy(double roll, double pitch, double yaw);

enum class RobotCarPoses {
  kIns,    // INS solution only (lever arm to the vehicle frame applied)
  kVo,     // VO chain, each unbroken segment anchored at its first INS-covered pose
  kVoIns,  // VO shape, each segment fitted to the INS (rotation + translation), INS velocity
};
inline constexpr auto kRobotCarPosesNames = make_enum_table<RobotCarPoses>(
    {{RobotCarPoses::kIns, "ins"}, {RobotCarPoses::kVo, "vo"}, {RobotCarPoses::kVoIns, "vo+ins"}});

struct RobotCarOptions {
  RobotCarPoses poses = RobotCarPoses::kVoIns;
  std::string camera = "stereo/centre";    // stereo/centre|left|right, mono_left|right|rear
  std::string env;                         // empty: the run's date-time (folder name)
  std::filesystem::path models;            // SDK models folder (fx fy cx cy + G_camera_image)
  std::filesystem::path extrinsics;        // SDK extrinsics folder (ins.txt)
  std::optional<std::array<int, 4>> crop;  // x, y, w, h of the native image
  std::filesystem::path lut;               // undistortion LUT (float64 u then v planes)

  // Empty when valid, else "field = value: rule": an unknown camera, a crop outside its image.
  std::string check() const;
};

// The folders bundled with dgkit (copies of the SDK's models/ and extrinsics/): share/dgkit/robotcar/ of
// an installed dgkit, else the source tree's convert/data/robotcar/ (dgkit::find_data).
std::filesystem::path robotcar_default_models();
std::filesystem::path robotcar_default_extrinsics();

class RobotCarReader final : public SourceReader {
 public:
  explicit RobotCarReader(RobotCarOptions opts) : opts_(std::move(opts)) {}
  ReaderInfo info() const override;
  SourceSequence read(const std::filesystem::path& run) const override;

 private:
  RobotCarOptions opts_;
};

}  // namespace dgkit::convert
