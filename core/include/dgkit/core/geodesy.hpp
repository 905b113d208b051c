#pragma once
// The dataset's local metric frame. All sequences of one dataset share one frame.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>

#include "dgkit/core/enum_table.hpp"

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

// The frames' names in the manifest and on the command line.
inline constexpr auto kFrameKindNames =
    make_enum_table<FrameKind>({{FrameKind::kEnuWgs84, "enu"}, {FrameKind::kKittiMercator, "kitti-mercator"}});
// kFrameKindNames.name(kind). (A std::string: CLI11 finds it by ADL for an option's default.)
std::string to_string(FrameKind kind);

// How many numbers a "LAT,LON[,ALT]" text may hold.
enum class LatLonAlt {
  kOptional,  // LAT,LON or LAT,LON,ALT (ALT 0 when absent)
  kRequired,  // LAT,LON,ALT
  kNone,      // LAT,LON (alt 0)
};
// Parses "LAT,LON[,ALT]": degrees (WGS84) and metres, comma-separated, blanks around the numbers
// allowed. False, out unchanged and *why (if given) set, when s is not that, a number is not
// finite, or |LAT| > 90 or |LON| > 180. *why: "expected LAT,LON,ALT in degrees and metres" (the
// form asked for) or "latitude/longitude out of range", for a message that names the input.
bool parse_lat_lon(std::string_view s, GeoPoint& out, LatLonAlt alt = LatLonAlt::kOptional, std::string* why = nullptr);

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
