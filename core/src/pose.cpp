#include "dgkit/core/pose.hpp"

#include <cmath>
#include <numbers>

namespace dgkit {

Eigen::Quaterniond quat_from_rpy(double roll, double pitch, double yaw) {
  // Closed form of qz(yaw) * qy(pitch) * qx(roll) (half angles), unit by construction.
  const double cr = std::cos(0.5 * roll), sr = std::sin(0.5 * roll);
  const double cp = std::cos(0.5 * pitch), sp = std::sin(0.5 * pitch);
  const double cy = std::cos(0.5 * yaw), sy = std::sin(0.5 * yaw);
  return Eigen::Quaterniond(cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr, cy * sp * cr + sy * cp * sr,
                            sy * cp * cr - cy * sp * sr);
}

Eigen::Vector3d rpy_from_quat(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p.
  const double sp = std::clamp(-R(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  double roll, yaw;
  if (std::abs(sp) < 1.0 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: put everything in yaw
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {wrap_angle(roll), pitch, wrap_angle(yaw)};
}

double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (a > -std::numbers::pi && a <= std::numbers::pi) return a;  // the common case, no fmod
  a = std::fmod(a, kTwoPi);
  if (a <= -std::numbers::pi) a += kTwoPi;
  if (a > std::numbers::pi) a -= kTwoPi;
  return a;
}

double heading_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d fwd = q * Eigen::Vector3d::UnitX();
  return std::atan2(fwd.y(), fwd.x());
}

PoseSample interpolate(const PoseSample& a, const PoseSample& b, double w) {
  PoseSample s;
  s.t = a.t + w * (b.t - a.t);
  s.p = a.p + w * (b.p - a.p);
  s.v = a.v + w * (b.v - a.v);
  s.q = a.q.slerp(w, b.q).normalized();
  return s;
}

}  // namespace dgkit
