// synth::make_recipe's pieces: the render camera, the format rates, the request check.
#include <gtest/gtest.h>

#include "dgkit/core/error.hpp"
#include "dgkit/synth/recipe.hpp"

using namespace dgkit;
using namespace dgkit::synth;

TEST(SynthRecipe, RenderCameraScalesFocalLengthsAndKeepsPixelCentres) {
  const CameraModel c{1242, 375, 721.5, 721.5, 609.5, 172.8};
  const CameraModel half = render_camera(c, 0, 0, 0.5);
  EXPECT_EQ(half.width, 621);
  EXPECT_EQ(half.height, 188);  // 187.5 rounds away from zero
  EXPECT_DOUBLE_EQ(half.fx, 721.5 * 0.5);
  EXPECT_DOUBLE_EQ(half.fy, 721.5 * 188.0 / 375.0);
  // The centre of pixel 0 (0.5 px from the edge) stays 0.5 px in: (c + 0.5) s - 0.5.
  EXPECT_DOUBLE_EQ(half.cx, (609.5 + 0.5) * 0.5 - 0.5);
  EXPECT_DOUBLE_EQ(half.cy, (172.8 + 0.5) * (188.0 / 375.0) - 0.5);
  const CameraModel w = render_camera(c, 414, 0, 0.0);  // height keeps the aspect
  EXPECT_EQ(w.height, 125);
  const CameraModel native = render_camera(c, 0, 0, 0.0);
  EXPECT_EQ(native.width, 1242);
  EXPECT_DOUBLE_EQ(native.cx, 609.5);
  try {
    render_camera(c, 1, 0, 0.0);
    ADD_FAILURE() << "no OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "width");
  }
}

TEST(SynthRecipe, FormatsHaveTheirOwnRates) {
  EXPECT_EQ(default_rate(RawFormat::kKitti), 10.0);
  EXPECT_EQ(default_rate(RawFormat::kRobotCar), 16.0);
  EXPECT_EQ(default_rate(RawFormat::kCarla), 20.0);
}

TEST(SynthRecipe, RequestCheckNamesTheField) {
  GenerateRequest r;
  r.frames = 1;
  EXPECT_EQ(r.check(), "frames = 1: expected 2..1000000");
  r.frames = 10;
  EXPECT_EQ(r.check(), "");
  r.origin = GeoPoint{95.0, 0.0, 0.0};
  EXPECT_EQ(r.check(), "origin = 95,0: latitude/longitude out of range");
  r.origin.reset();
  r.scale = 5;
  EXPECT_EQ(r.check(), "scale = 5: expected a factor in (0, 4]");
  // make_recipe refuses before it reads the map.
  r.style = "kitti";
  r.map = "/nonexistent.osm";
  try {
    make_recipe(r);
    ADD_FAILURE() << "no OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "scale");
  }
}

TEST(SynthRecipe, SafeEnvReplacesWhatLabelsCannotHold) {
  EXPECT_EQ(safe_env("ClearNoon"), "ClearNoon");
  EXPECT_EQ(safe_env("Town 01/a"), "Town_01_a");
  EXPECT_EQ(safe_env(""), "dgsynth");
}
