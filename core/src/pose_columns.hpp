#pragma once
// The 13 pose columns (x, y, z, roll, pitch, yaw, vx, vy, vz, speed, lat, lon, alt) that
// frames.csv and pose set files share: parsed and checked once for both.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/core/dataset.hpp"

namespace dgkit::detail {

// cols[first .. first + 12] into f's pose fields; names[first + k] is column k's name. DataError
// naming fp, line_no and the column for a number that is not finite, an angle outside
// [-pi, pi], a negative speed or a latitude/longitude outside WGS84 range.
void parse_pose_columns(const std::vector<std::string_view>& cols, std::size_t first, const char* const* names,
                        const std::string& fp, std::int64_t line_no, Frame& f);

}  // namespace dgkit::detail
