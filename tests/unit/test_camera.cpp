// CameraIntrinsics (core/camera.hpp): the one resize rule, (c + 0.5) s - 0.5, and crops, against
// hand-computed numbers; the dataset's and the renderer's cameras are these intrinsics.
#include <gtest/gtest.h>

#include "dgkit/core/camera.hpp"
#include "dgkit/core/dataset.hpp"

using namespace dgkit;

namespace {
// 1280x960, f (1000, 900), c (639.5, 479.5): the principal point at the image centre.
CameraIntrinsics camera() { return {1280, 960, 1000.0, 900.0, 639.5, 479.5}; }
}  // namespace

TEST(Camera, ScaledKeepsTheImageEdgeAndCentre) {
  const CameraIntrinsics s = camera().scaled(0.25, 0.5);
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 480);
  EXPECT_DOUBLE_EQ(s.fx, 250.0);
  EXPECT_DOUBLE_EQ(s.fy, 450.0);
  EXPECT_DOUBLE_EQ(s.cx, 159.5);  // (639.5 + 0.5) 0.25 - 0.5: still the centre of 320
  EXPECT_DOUBLE_EQ(s.cy, 239.5);  // (479.5 + 0.5) 0.5 - 0.5
  // Off centre: c = 100 at s = 2 is (100.5) 2 - 0.5 = 200.5, not 200.
  CameraIntrinsics c = camera();
  c.cx = 100.0;
  EXPECT_DOUBLE_EQ(c.scaled(2.0, 1.0).cx, 200.5);
  EXPECT_EQ(c.scaled(2.0, 1.0).width, 2560);
}

TEST(Camera, ResizedTakesTheExactSize) {
  const CameraIntrinsics r = camera().resized(400, 200);
  EXPECT_EQ(r.width, 400);
  EXPECT_EQ(r.height, 200);
  EXPECT_DOUBLE_EQ(r.fx, 312.5);                    // 1000 * 400 / 1280
  EXPECT_DOUBLE_EQ(r.fy, 187.5);                    // 900 * 200 / 960
  EXPECT_DOUBLE_EQ(r.cx, 199.5);                    // 640 * 0.3125 - 0.5
  EXPECT_DOUBLE_EQ(r.cy, 480.0 * 200 / 960 - 0.5);  // 99.5
}

TEST(Camera, CroppedMovesThePrincipalPoint) {
  const CameraIntrinsics k = camera().cropped(0, 200, 1280, 760);  // the paper's RobotCar crop
  EXPECT_EQ(k.width, 1280);
  EXPECT_EQ(k.height, 760);
  EXPECT_DOUBLE_EQ(k.cx, 639.5);
  EXPECT_DOUBLE_EQ(k.cy, 279.5);
  EXPECT_DOUBLE_EQ(k.fx, 1000.0);
  // then resized to 400x200: cy = (279.5 + 0.5) * 200 / 760 - 0.5
  EXPECT_DOUBLE_EQ(k.resized(400, 200).cy, 280.0 * 200 / 760 - 0.5);
}

TEST(Camera, DatasetModelKeepsItsLabelsThroughNewIntrinsics) {
  CameraModel m;
  static_cast<CameraIntrinsics&>(m) = camera();
  m.source = "robotcar:stereo_narrow_left";
  const CameraModel r = m.with(m.resized(640, 480));
  EXPECT_EQ(r.source, "robotcar:stereo_narrow_left");
  EXPECT_EQ(r.model, "pinhole");
  EXPECT_EQ(r.width, 640);
  EXPECT_DOUBLE_EQ(r.fx, 500.0);
  EXPECT_DOUBLE_EQ(r.cx, 319.5);
}
