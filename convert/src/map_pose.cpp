#include "dgkit/convert/map_pose.hpp"

namespace dgkit::convert {

PoseRecord pose_in_map(const LocalFrame& map, std::int64_t t_ns, const Eigen::Vector3d& p_enu,
                       const Eigen::Quaterniond& q_enu, const Eigen::Vector3d& v_enu, std::int64_t record) {
  PoseRecord r;
  r.t_ns = t_ns;
  r.record = record;
  r.geo = map.reverse(p_enu);
  const Eigen::Matrix3d Et = map.enu_to_frame(r.geo).transpose();
  r.q_local = (Eigen::Quaterniond(Et) * q_enu).normalized();
  r.v_local = Et * v_enu;
  return r;
}

}  // namespace dgkit::convert
