#include <gtest/gtest.h>

#include <numbers>

#include "dgkit/convert/kitti.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/pose.hpp"

using namespace dgkit;
using namespace dgkit::convert;

namespace {
const std::string kDrive = std::string(DGKIT_SAMPLES_DIR) + "/kitti/2011_09_26/2011_09_26_drive_0000_sync";
std::string line_with(std::size_t field, const std::string& value) {
  std::string s;
  for (std::size_t i = 0; i < 30; ++i) s += (i == field ? value : std::to_string(i + 1)) + " ";
  return s;
}
}  // namespace

TEST(Kitti, FieldNamesFollowTheDevkitNotTheDataformatLabels) {
  EXPECT_STREQ(kOxtsFields[12], "ay");
  EXPECT_STREQ(kOxtsFields[13], "az");  // dataformat.txt says "ay" twice
  EXPECT_STREQ(kOxtsFields[25], "navstat");
}

TEST(Kitti, ParseOxtsLineErrorsNameFieldAndLine) {
  const auto p = parse_oxts_line(line_with(99, ""), "f.txt", 1);
  EXPECT_EQ(p.v[29], 30.0);
  try {
    parse_oxts_line(line_with(6, "1.0e"), "f.txt", 4);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "file 'f.txt' line 4: OXTS field 7 'vn': expected a finite number, got '1.0e'");
    EXPECT_EQ(e.line(), 4);
  }
  EXPECT_THROW(parse_oxts_line(line_with(2, "inf"), "f.txt", 1), DataError);
  EXPECT_THROW(parse_oxts_line("1 2 3", "f.txt", 1), DataError);
  EXPECT_THROW(parse_oxts_line(line_with(0, "91"), "f.txt", 1), DataError);  // latitude
}

TEST(Kitti, PoseFromOxtsMapsVelocityToEnu) {
  OxtsPacket p;
  p.v[0] = 49;
  p.v[1] = 8;
  p.v[5] = std::numbers::pi / 2;  // heading north
  p.v[6] = 3.0;                   // vn
  p.v[7] = -1.0;                  // ve
  p.v[10] = 0.5;                  // vu
  const PoseRecord r = pose_from_oxts(p, 42, 7);
  EXPECT_EQ(r.v_local, Eigen::Vector3d(-1.0, 3.0, 0.5));
  EXPECT_NEAR(heading_of(r.q_local), std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(r.t_ns, 42);
  EXPECT_EQ(r.record, 7);
}

TEST(Kitti, ReadsTheSampleDrive) {
  const SourceSequence s = KittiReader({}).read(kDrive);
  EXPECT_EQ(s.name, "2011_09_26_drive_0000_sync");
  EXPECT_EQ(s.env, "kitti");
  EXPECT_EQ(s.poses.size(), 154u);
  EXPECT_EQ(s.images.size(), 154u);
  EXPECT_TRUE(s.qa.empty());
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_DOUBLE_EQ(s.camera->fx, 721.5377);
  EXPECT_DOUBLE_EQ(s.camera->cy, 172.854);
  EXPECT_EQ(s.camera->width, 1242);
  EXPECT_EQ(s.camera->height, 375);
  EXPECT_DOUBLE_EQ(s.poses[0].geo.lat, 49.011212804408);
  // Stamps parsed exactly: 2011-09-26 11:02:25.966383713.
  EXPECT_EQ(s.poses[0].t_ns, ((15243LL * 24 + 11) * 60 + 2) * 60 * 1'000'000'000LL + 25'966'383'713LL);
}

TEST(Kitti, CameraChoiceAndMissingCalib) {
  KittiOptions o;
  o.camera = "image_03";
  EXPECT_THROW(KittiReader(o).read(kDrive), DataError);  // no image_03 folder in the sample
  EXPECT_THROW(read_kitti_camera(kDrive + "/oxts/timestamps.txt", 2), DataError);
}

TEST(Kitti, OptionsCheckNamesTheCameraField) {
  KittiOptions o;
  EXPECT_EQ(o.check(), "");
  o.camera = "image_07";
  EXPECT_EQ(o.check(), "camera = 'image_07': expected image_00, image_01, image_02 or image_03");
  try {
    (void)KittiReader(o).read(kDrive);
    ADD_FAILURE() << "expected an OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "camera");
  }
}
