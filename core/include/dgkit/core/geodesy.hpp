#pragma once
// The dataset's local metric frame. All sequences of one dataset share one frame.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>

namespace dgkit {

struct GeoPoint {
  double lat = 0.0;  // degrees, WGS84
  double lon = 0.0;  // degrees, WGS84
  double alt = 0.0;  // metres above the ellipsoid (as the source reports it)
};

enum class FrameKind {
  // East-North-Up tangent plane at the origin on the WGS84 ellipsoid (geodetic -> ECEF -> ENU).
  kEnuWgs84,
  // The KITTI devkit / pykitti spherical Mercator (radius 6378137 m, scale cos(lat0)); about
  // 0.1 % off in scale at 49 deg N. Only for reproducing numbers computed with the devkit.
  kKittiMercator,
};

std::string_view to_string(FrameKind kind);
// Accepts "enu" and "kitti-mercator"; returns false otherwise.
bool parse_frame_kind(std::string_view s, FrameKind& out);

class LocalFrame {
 public:
  LocalFrame(FrameKind kind, GeoPoint origin);
  ~LocalFrame();
  LocalFrame(const LocalFrame&);
  LocalFrame& operator=(const LocalFrame&);

  FrameKind kind() const { return kind_; }
  const GeoPoint& origin() const { return origin_; }

  // Geodetic position to frame coordinates (x east, y north, z up; metres).
  Eigen::Vector3d forward(const GeoPoint& g) const;
  // Rotation taking a vector in the local ENU axes at g into the frame's axes. Identity for
  // the Mercator frame (the devkit applies the packet's attitude unchanged).
  Eigen::Matrix3d enu_to_frame(const GeoPoint& g) const;
  // Frame coordinates back to geodetic.
  GeoPoint reverse(const Eigen::Vector3d& p) const;

 private:
  struct Impl;
  FrameKind kind_;
  GeoPoint origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgkit
