#include <gtest/gtest.h>

#include <numbers>

#include "dgkit/core/pose.hpp"

using namespace dgkit;
constexpr double kPi = std::numbers::pi;

TEST(Pose, RpyRoundTrip) {
  for (double r : {-3.0, -0.5, 0.0, 0.3, 3.1})
    for (double p : {-1.4, -0.2, 0.0, 0.7})
      for (double y : {-3.1, -1.2219, 0.0, 2.0, kPi}) {
        const Eigen::Vector3d back = rpy_from_quat(quat_from_rpy(r, p, y));
        EXPECT_NEAR(back.x(), r, 1e-12);
        EXPECT_NEAR(back.y(), p, 1e-12);
        EXPECT_NEAR(std::abs(wrap_angle(back.z() - y)), 0.0, 1e-12);
      }
}

TEST(Pose, ConventionMatchesKittiOxts) {
  // yaw 0 = east, counter-clockwise: yaw 90 deg points the nose north.
  const Eigen::Vector3d fwd = quat_from_rpy(0, 0, kPi / 2) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(fwd.y(), 1.0, 1e-15);
  // pitch positive = front down.
  const Eigen::Vector3d nose = quat_from_rpy(0, 0.1, 0) * Eigen::Vector3d::UnitX();
  EXPECT_LT(nose.z(), 0.0);
  // roll positive = left side up.
  const Eigen::Vector3d left = quat_from_rpy(0.1, 0, 0) * Eigen::Vector3d::UnitY();
  EXPECT_GT(left.z(), 0.0);
  EXPECT_NEAR(heading_of(quat_from_rpy(0.2, -0.3, 1.1)), 1.1, 1e-12);
}

TEST(Pose, InterpolateLinearAndSlerp) {
  PoseSample a, b;
  a.t = 0;
  b.t = 2;
  a.p = {0, 0, 0};
  b.p = {4, 2, 0};
  a.q = quat_from_rpy(0, 0, 3.0);
  b.q = quat_from_rpy(0, 0, -3.0);  // across the +-pi seam: the short way round
  const PoseSample m = interpolate(a, b, 0.25);
  EXPECT_DOUBLE_EQ(m.t, 0.5);
  EXPECT_TRUE(m.p.isApprox(Eigen::Vector3d(1, 0.5, 0)));
  const double expected = wrap_angle(3.0 + 0.25 * (2 * kPi - 6.0));
  EXPECT_NEAR(wrap_angle(rpy_from_quat(m.q).z() - expected), 0.0, 1e-12);
  EXPECT_NEAR(wrap_angle(3.7), 3.7 - 2 * kPi, 1e-15);
}

TEST(Pose, ClosedFormMatchesAxisAngleProduct) {
  for (double r : {-2.0, 0.1, 1.3})
    for (double p : {-0.7, 0.0, 0.4})
      for (double y : {-3.0, 0.5, 2.9}) {
        const Eigen::Matrix3d ref =
            (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                .toRotationMatrix();
        EXPECT_TRUE(quat_from_rpy(r, p, y).toRotationMatrix().isApprox(ref, 1e-14));
      }
}
