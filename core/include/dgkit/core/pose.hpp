#pragma once
// Attitude convention of dgkit (ENU world, body x forward, y left, z up):
//   R = Rz(yaw) * Ry(pitch) * Rx(roll); yaw 0 = east, counter-clockwise positive;
//   pitch positive = nose down; roll positive = left side up. Same as the KITTI OXTS unit.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dgkit {

Eigen::Quaterniond quat_from_rpy(double roll, double pitch, double yaw);
// Returns (roll, pitch, yaw) with roll, yaw in (-pi, pi], pitch in [-pi/2, pi/2].
Eigen::Vector3d rpy_from_quat(const Eigen::Quaterniond& q);
// Wraps an angle to (-pi, pi].
double wrap_angle(double a);
// Heading (yaw) of a body orientation: angle of its forward axis projected on the ground.
double heading_of(const Eigen::Quaterniond& q);

struct PoseSample {
  double t = 0.0;  // seconds on any common clock
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

// Linear position and velocity, slerp orientation, at fraction w in [0, 1] from a to b.
PoseSample interpolate(const PoseSample& a, const PoseSample& b, double w);

}  // namespace dgkit
