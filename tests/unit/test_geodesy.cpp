// The real-packet check of issue #2: KITTI tracking sequence 0000 OXTS packets (copied into
// samples/kitti unchanged) against the reference displacements in shared/data/README.md,
// which were computed independently (geodetic -> ECEF -> ENU, and the devkit's Mercator).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dgkit/convert/kitti.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/geodesy.hpp"

using namespace dgkit;

namespace {
GeoPoint packet(int i) {
  char name[128];
  std::snprintf(name, sizeof name, "/kitti/2011_09_26/2011_09_26_drive_0000_sync/oxts/data/%010d.txt", i);
  const std::string path = std::string(DGKIT_SAMPLES_DIR) + name;
  const std::string body = read_file(path);
  const auto p = convert::parse_oxts_line(body.substr(0, body.find('\n')), path, 1);
  return {p.v[0], p.v[1], p.v[2]};
}

void expect_near_mm(const Eigen::Vector3d& got, double x, double y, double z) {
  EXPECT_NEAR(got.x(), x, 1e-3);
  EXPECT_NEAR(got.y(), y, 1e-3);
  EXPECT_NEAR(got.z(), z, 1e-3);
}
}  // namespace

TEST(Geodesy, RealPacketsEnuWgs84MatchReference) {
  const LocalFrame f(FrameKind::kEnuWgs84, packet(0));
  expect_near_mm(f.forward(packet(1)), 0.112141, -0.314807, 0.011978);
  expect_near_mm(f.forward(packet(153)), 29.609530, -54.729843, -0.374846);
}

TEST(Geodesy, RealPacketsKittiMercatorMatchReference) {
  const LocalFrame f(FrameKind::kKittiMercator, packet(0));
  expect_near_mm(f.forward(packet(1)), 0.111925, -0.315112, 0.011978);
  expect_near_mm(f.forward(packet(153)), 29.552195, -54.782592, -0.374542);
}

TEST(Geodesy, ConventionsDifferByTheDocumentedScale) {
  const LocalFrame e(FrameKind::kEnuWgs84, packet(0));
  const LocalFrame m(FrameKind::kKittiMercator, packet(0));
  const double d = (e.forward(packet(153)) - m.forward(packet(153))).head<2>().norm();
  EXPECT_NEAR(d, 0.078, 0.002);  // 7.8 cm over 62 m
}

TEST(Geodesy, ForwardReverseRoundTrip) {
  for (FrameKind k : {FrameKind::kEnuWgs84, FrameKind::kKittiMercator}) {
    const LocalFrame f(k, {51.7553, -1.2691, 60.0});
    const GeoPoint g{51.7643, -1.2543, 75.5};
    const GeoPoint back = f.reverse(f.forward(g));
    EXPECT_NEAR(back.lat, g.lat, 1e-10);
    EXPECT_NEAR(back.lon, g.lon, 1e-10);
    EXPECT_NEAR(back.alt, g.alt, 1e-6);
  }
}

TEST(Geodesy, EnuRotationAccountsForMeridianConvergence) {
  const LocalFrame f(FrameKind::kEnuWgs84, {49.0, 8.4, 100.0});
  EXPECT_TRUE(f.enu_to_frame({49.0, 8.4, 100.0}).isIdentity(1e-12));
  // 0.1 deg further east, north at the point is rotated by about dlon * sin(lat).
  const Eigen::Matrix3d R = f.enu_to_frame({49.0, 8.5, 100.0});
  const Eigen::Vector3d north = R * Eigen::Vector3d::UnitY();
  const double angle = std::atan2(-north.x(), north.y());
  EXPECT_NEAR(angle, 0.1 * std::numbers::pi / 180 * std::sin(49.0 * std::numbers::pi / 180), 1e-6);
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12));
}

TEST(Geodesy, FrameKindNamesAreTheManifestSpellings) {
  FrameKind k = FrameKind::kEnuWgs84;
  EXPECT_TRUE(kFrameKindNames.parse("kitti-mercator", k));
  EXPECT_EQ(k, FrameKind::kKittiMercator);
  EXPECT_FALSE(kFrameKindNames.parse("ENU", k));
  EXPECT_EQ(to_string(FrameKind::kEnuWgs84), "enu");
  EXPECT_EQ(kFrameKindNames.choices(), "enu or kitti-mercator");
}

TEST(Geodesy, ParseLatLonTakesTheFormAskedFor) {
  GeoPoint g;
  EXPECT_TRUE(parse_lat_lon("51.752, -1.2577", g));
  EXPECT_DOUBLE_EQ(g.lat, 51.752);
  EXPECT_DOUBLE_EQ(g.lon, -1.2577);
  EXPECT_DOUBLE_EQ(g.alt, 0.0);
  EXPECT_TRUE(parse_lat_lon("49,8.4,112.5", g, LatLonAlt::kRequired));
  EXPECT_DOUBLE_EQ(g.alt, 112.5);
  std::string why;
  EXPECT_FALSE(parse_lat_lon("49,8.4", g, LatLonAlt::kRequired, &why));
  EXPECT_EQ(why, "expected LAT,LON,ALT in degrees and metres");
  EXPECT_DOUBLE_EQ(g.lat, 49.0);  // unchanged
  EXPECT_FALSE(parse_lat_lon("49,8.4,1", g, LatLonAlt::kNone, &why));
  EXPECT_EQ(why, "expected LAT,LON in degrees");
  EXPECT_FALSE(parse_lat_lon("49,x", g, LatLonAlt::kOptional, &why));
  EXPECT_EQ(why, "expected LAT,LON[,ALT] in degrees and metres");
  EXPECT_FALSE(parse_lat_lon("49,8,inf", g, LatLonAlt::kOptional, &why));
  EXPECT_FALSE(parse_lat_lon("", g));
  EXPECT_FALSE(parse_lat_lon("91,8", g, LatLonAlt::kOptional, &why));
  EXPECT_EQ(why, "latitude/longitude out of range");
  EXPECT_FALSE(parse_lat_lon("-45,180.5", g, LatLonAlt::kOptional, &why));
  EXPECT_TRUE(parse_lat_lon("-90,180", g));
}
