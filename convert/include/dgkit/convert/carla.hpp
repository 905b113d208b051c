#pragma once
// CARLA: per-frame measurement folders (carla_garage / TransFuser layout: measurements/NNNN.json
// or .json.gz beside rgb/NNNN.png|jpg) and the native recorder file (.log). See
// docs/source-carla.md.
#include <map>
#include <optional>
#include <string>

#include "dgkit/convert/source.hpp"

namespace dgkit::convert {

// CARLA (Unreal) world: left-handed, x forward, y right, z up, metres (recorder: cm), rotation
// (roll, pitch, yaw) in degrees, yaw clockwise seen from above. ENU = (x, -y, z); attitude
// Rz(-yaw) Ry(-pitch) Rx(roll) in dgkit's convention (docs/source-carla.md derives it).
Eigen::Vector3d enu_from_carla(const Eigen::Vector3d& p);
Eigen::Quaterniond enu_from_carla_rpy_deg(double roll, double pitch, double yaw);
// A CARLA transform matrix (Transform.get_matrix(), rotation columns = body axes in CARLA
// world) as a dgkit attitude: S R S with S = diag(1, -1, 1).
Eigen::Quaterniond enu_from_carla_matrix(const Eigen::Matrix3d& R);

// An ego pose in the ENU axes of the CARLA map: the one rule of every CARLA-world source
// (`dgconvert carla` measurements and recorders, `dgconvert bench2drive`).
struct CarlaEnuPose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();            // m, ENU = (x, -y, z) CARLA
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // body -> ENU
};
// From a world-from-body transform (carla.Transform.get_matrix(): carla_garage's ego_matrix, the
// inverse of Bench2Drive's world2ego): position and full attitude.
CarlaEnuPose enu_from_carla_transform(const Eigen::Matrix4d& world_from_body);
// From a CARLA world position and the IMU compass (rad, 0 = north = -y CARLA, clockwise seen from
// above): yaw = pi/2 - compass, roll = pitch = 0.
CarlaEnuPose enu_from_carla_compass(const Eigen::Vector3d& p_carla, double compass);

// The hero's track in a recorder file.
struct RecorderFrame {
  std::uint64_t frame = 0;
  double elapsed_s = 0.0;
  Eigen::Vector3d location_m = Eigen::Vector3d::Zero();    // CARLA world, metres
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  // roll, pitch, yaw
  std::int64_t offset = 0;                                 // byte offset of the Position packet
};
struct RecorderLog {
  std::uint16_t version = 0;
  std::string map;
  std::int64_t date = 0;
  std::uint32_t hero = 0;
  std::vector<RecorderFrame> frames;            // frames with a hero Position
  std::map<int, std::int64_t> unknown_packets;  // id -> count, skipped by size
};
// Throws DataError(file, 0, "... at byte offset N ...") on a malformed file.
RecorderLog read_carla_recorder(const std::filesystem::path& file);

// The latitude/longitude of the inertial origin (x = y = 0) of an OpenDRIVE file, through its
// <geoReference> (core/georeference.hpp: PROJ; "+lat_0=49 +lon_0=8" gives 49, 8); alt 0.
// Throws DataError if absent or not a projection PROJ knows.
GeoPoint read_xodr_georeference(const std::filesystem::path& xodr);

struct CarlaOptions {
  std::string env;                  // empty: the recorder's map name, or "carla"
  std::filesystem::path image_dir;  // recorder: frame-numbered images (NNNN.png|jpg)
  double fps = 20.0;                // measurement folders: frames per second of NNNN
  GeoPoint georef;                  // map georeference; the dataset origin unless one is given

  // Empty when valid, else "field = value: rule" (fps > 0, georef in range).
  std::string check() const;
};

class CarlaReader final : public SourceReader {
 public:
  explicit CarlaReader(CarlaOptions opts) : opts_(std::move(opts)) {}
  ReaderInfo info() const override;
  // A measurement folder (holding measurements/) or a recorder .log file.
  SourceSequence read(const std::filesystem::path& input) const override;

 private:
  SourceSequence read_measurements(const std::filesystem::path& dir) const;
  SourceSequence read_recorder(const std::filesystem::path& log) const;
  CarlaOptions opts_;
};

}  // namespace dgkit::convert
