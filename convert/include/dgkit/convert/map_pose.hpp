#pragma once
// Pose records of sources whose poses live in a metric map frame placed on the globe as an ENU
// tangent plane (CARLA and Bench2Drive at the OpenDRIVE georeference, nuScenes at its map
// origin): one conversion for all of them.
#include "dgkit/convert/source.hpp"

namespace dgkit::convert {

// The record of a pose given in the map's ENU frame (map: kEnuWgs84 at the map's origin):
// p_enu (m), q_enu (body -> map ENU), v_enu (m/s, map ENU axes). The position becomes lat/lon/alt
// and the attitude and velocity are rotated into the local ENU axes at that position.
PoseRecord pose_in_map(const LocalFrame& map, std::int64_t t_ns, const Eigen::Vector3d& p_enu,
                       const Eigen::Quaterniond& q_enu, const Eigen::Vector3d& v_enu, std::int64_t record);

}  // namespace dgkit::convert
