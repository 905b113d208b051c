#include "dgkit/core/geodesy.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "dgkit/core/text.hpp"

namespace dgkit {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMercatorRadius = 6378137.0;  // what the KITTI devkit uses
}  // namespace

std::string to_string(FrameKind kind) { return std::string(kFrameKindNames.name(kind)); }

bool parse_lat_lon(std::string_view s, GeoPoint& out, LatLonAlt alt, std::string* why) {
  const auto fail = [&](const char* rule) {
    if (why) *why = rule;
    return false;
  };
  const char* form = alt == LatLonAlt::kRequired ? "expected LAT,LON,ALT in degrees and metres"
                     : alt == LatLonAlt::kNone   ? "expected LAT,LON in degrees"
                                                 : "expected LAT,LON[,ALT] in degrees and metres";
  const auto parts = text::split(s, ',');
  const bool count_ok = alt == LatLonAlt::kRequired ? parts.size() == 3
                        : alt == LatLonAlt::kNone   ? parts.size() == 2
                                                    : parts.size() == 2 || parts.size() == 3;
  if (!count_ok) return fail(form);
  double v[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < parts.size(); ++i)
    if (!text::parse_double(text::trim(parts[i]), v[i]) || !std::isfinite(v[i])) return fail(form);
  if (std::abs(v[0]) > 90 || std::abs(v[1]) > 180) return fail("latitude/longitude out of range");
  out = {v[0], v[1], v[2]};
  return true;
}

struct LocalFrame::Impl {
  GeographicLib::LocalCartesian enu;
  double merc_scale = 1.0;
  Eigen::Vector2d merc_origin = Eigen::Vector2d::Zero();
};

LocalFrame::LocalFrame(FrameKind kind, GeoPoint origin)
    : kind_(kind), origin_(origin), impl_(std::make_unique<Impl>()) {
  impl_->enu.Reset(origin.lat, origin.lon, origin.alt);
  impl_->merc_scale = std::cos(origin.lat * kDeg);
  const double s = impl_->merc_scale * kMercatorRadius;
  impl_->merc_origin = {s * origin.lon * kDeg, s * std::log(std::tan((90.0 + origin.lat) * kDeg / 2.0))};
}

LocalFrame::~LocalFrame() = default;
LocalFrame::LocalFrame(const LocalFrame& o)
    : kind_(o.kind_), origin_(o.origin_), impl_(std::make_unique<Impl>(*o.impl_)) {}
LocalFrame& LocalFrame::operator=(const LocalFrame& o) {
  if (this != &o) {
    kind_ = o.kind_;
    origin_ = o.origin_;
    impl_ = std::make_unique<Impl>(*o.impl_);
  }
  return *this;
}

Eigen::Vector3d LocalFrame::forward(const GeoPoint& g) const {
  if (kind_ == FrameKind::kKittiMercator) {
    const double s = impl_->merc_scale * kMercatorRadius;
    return {s * g.lon * kDeg - impl_->merc_origin.x(),
            s * std::log(std::tan((90.0 + g.lat) * kDeg / 2.0)) - impl_->merc_origin.y(), g.alt - origin_.alt};
  }
  Eigen::Vector3d p;
  impl_->enu.Forward(g.lat, g.lon, g.alt, p.x(), p.y(), p.z());
  return p;
}

Eigen::Matrix3d LocalFrame::enu_to_frame(const GeoPoint& g) const {
  if (kind_ == FrameKind::kKittiMercator) return Eigen::Matrix3d::Identity();
  double x, y, z;
  std::vector<double> M(9);
  impl_->enu.Forward(g.lat, g.lon, g.alt, x, y, z, M);
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = M[static_cast<std::size_t>(3 * r + c)];
  return R;
}

GeoPoint LocalFrame::reverse(const Eigen::Vector3d& p) const {
  GeoPoint g;
  if (kind_ == FrameKind::kKittiMercator) {
    const double s = impl_->merc_scale * kMercatorRadius;
    g.lon = (p.x() + impl_->merc_origin.x()) / s / kDeg;
    g.lat = 2.0 * std::atan(std::exp((p.y() + impl_->merc_origin.y()) / s)) / kDeg - 90.0;
    g.alt = p.z() + origin_.alt;
    return g;
  }
  impl_->enu.Reverse(p.x(), p.y(), p.z(), g.lat, g.lon, g.alt);
  return g;
}

}  // namespace dgkit
