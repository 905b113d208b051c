#pragma once
// Private to the raw-format writers (writers*.cpp): what the three formats share (number
// formatting, the log clock, the true pose of a state, GNSS/INS noise, the sample schedule)
// and one writer per format: writers_kitti.cpp, writers_robotcar.cpp, writers_carla.cpp.
// writers.cpp holds the shared part, the ground truth and make_raw_log().
#include <Eigen/Geometry>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "dgkit/synth/writers.hpp"
#include "drive_random.hpp"

namespace dgkit::synth::detail {

std::string g(double v);  // text::format_double, with no "-0"

// Broken-down UTC time of ns since the epoch.
struct Civil {
  int year, month, day, hour, minute, second;
  std::int64_t nanos;
};
Civil civil(std::int64_t ns);

// The true pose of a state: position, attitude, velocity in the frame (ENU of the origin).
struct Pose {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  Eigen::Vector3d v;
};
Pose truth(const VehicleState& s);

Eigen::Matrix3d small_rotation(const Eigen::Vector3d& w);  // exp of the rotation vector w

// GNSS/INS noise: white position/attitude/velocity noise, Gauss-Markov position bias, a
// constant heading bias.
class InsNoise {
 public:
  InsNoise(const NoiseOptions& o, std::uint64_t seed, std::uint64_t stream);
  void apply(Pose& x, double dt);
  double imu_noise(double sigma_v);

 private:
  double sigma(int axis) const { return o_.pos_bias_m * (axis == 2 ? 2.0 : 1.0); }
  NoiseOptions o_;
  Rng rng_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  double yaw_bias_ = 0.0;
};

// A frame position with attitude and velocity in the local ENU axes at it (what GNSS/INS
// units report).
struct Geo {
  GeoPoint geo;
  Eigen::Vector3d rpy;      // dgkit convention, local ENU axes
  Eigen::Vector3d v_local;  // ENU at the point
  Eigen::Matrix3d R_local;
};
Geo to_geo(const LocalFrame& f, const Pose& x);

struct Schedule {
  std::size_t per_image = 0;        // integration steps per camera frame
  std::vector<std::size_t> images;  // state index of each camera frame
  std::vector<std::size_t> poses;   // state index of each pose-stream sample
  std::set<std::size_t> all;        // ground-truth rows
};

// The log clock of state k: start plus its drive time.
std::int64_t t_ns_of(const Drive& d, std::size_t k, std::int64_t start);

// The files and image slots of each format (log.inputs: what to pass to dgconvert).
void write_kitti(const Drive& d, const LogOptions& o, const Schedule& s, std::int64_t start, RawLog& log);
void write_robotcar(const Drive& d, const LogOptions& o, const Schedule& s, std::int64_t start, RawLog& log);
void write_carla(const Drive& d, const LogOptions& o, const Schedule& s, RawLog& log);

// The traffic's ground truth at the camera frames (writers_traffic.cpp): scene.csv (sequence:
// the name dgconvert gives the log's sequence) and traffic.csv.
std::string scene_tag(const SceneState& sc, double speed);
std::string scene_csv(const Drive& d, const RawLog& log, const std::string& sequence);
std::string traffic_csv(const Drive& d, const RawLog& log);

}  // namespace dgkit::synth::detail
