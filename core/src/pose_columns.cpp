#include "pose_columns.hpp"

#include <cmath>
#include <numbers>

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit::detail {

void parse_pose_columns(const std::vector<std::string_view>& cols, std::size_t first, const char* const* names,
                        const std::string& fp, std::int64_t line_no, Frame& f) {
  double v[13];
  for (std::size_t k = 0; k < 13; ++k)
    if (!text::parse_double(cols[first + k], v[k]) || !std::isfinite(v[k]))
      throw DataError(fp, line_no,
                      std::string("column '") + names[first + k] + "': expected a finite number, got '" +
                          std::string(cols[first + k]) + "'");
  constexpr double kPi = std::numbers::pi + 1e-9;
  for (std::size_t k = 3; k < 6; ++k)
    if (std::abs(v[k]) > kPi)
      throw DataError(fp, line_no,
                      std::string("column '") + names[first + k] + "': angle outside [-pi, pi] (radians expected)");
  if (v[9] < 0) throw DataError(fp, line_no, "column 'speed': negative");
  if (std::abs(v[10]) > 90 || std::abs(v[11]) > 180)
    throw DataError(fp, line_no, "columns 'lat'/'lon': outside WGS84 range (degrees expected)");
  f.p = {v[0], v[1], v[2]};
  f.roll = v[3];
  f.pitch = v[4];
  f.yaw = v[5];
  f.v = {v[6], v[7], v[8]};
  f.speed = v[9];
  f.geo = {v[10], v[11], v[12]};
}

}  // namespace dgkit::detail
