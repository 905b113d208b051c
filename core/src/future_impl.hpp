#pragma once
// The one definition of a frame's future points (future.hpp), shared by future_of (future.cpp)
// and FutureSampler (future_sampler.cpp): which frames bracket each query time, and the ego frame.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/core/pose.hpp"

namespace dgkit::detail {

// A pose on the ground: position and forward axis, dataset frame.
struct Ground {
  double px = 0, py = 0, fx = 1, fy = 0;
};

inline Eigen::Quaterniond frame_quat(const Frame& f) { return quat_from_rpy(f.roll, f.pitch, f.yaw); }

// max_gap_s in nanoseconds, as the brackets compare it.
inline std::int64_t max_gap_ns_of(double max_gap_s) { return static_cast<std::int64_t>(std::llround(max_gap_s * 1e9)); }

// The time target of query time t after the frame at t_ns, rounded to nanoseconds.
inline std::int64_t query_target(std::int64_t t_ns, double t) {
  return t_ns + static_cast<std::int64_t>(t >= 0 ? t * 1e9 + 0.5 : t * 1e9 - 0.5);
}

// The figures of a future point from its ground pose g, in the ego frame of the frame at cur with
// heading cos c, sin s (x along the heading, y to the left); yaw when with_yaw.
inline void ego_point(const Ground& g, const Eigen::Vector3d& cur, double c, double s, bool with_yaw, FuturePoint& fp) {
  const double dx = g.px - cur.x();
  const double dy = g.py - cur.y();
  fp.x = c * dx + s * dy;
  fp.y = -s * dx + c * dy;
  // The forward axis on the ground, rotated into the ego frame.
  const double hx = c * g.fx + s * g.fy, hy = -s * g.fx + c * g.fy;
  const double hn = std::sqrt(hx * hx + hy * hy);
  if (with_yaw) fp.yaw = std::atan2(hy, hx);
  fp.cos_yaw = hn > 0 ? hx / hn : 1.0;
  fp.sin_yaw = hn > 0 ? hy / hn : 0.0;
  fp.valid = true;
}

// The bracket of target from frame j on (advanced monotonically for sorted query times, back to
// i for an earlier one): false past the sequence end or inside a gap longer than max_gap_ns, else
// j is the frame at target or the first of the two around it.
inline bool bracket(const std::vector<Frame>& fr, std::size_t i, std::int64_t target, std::int64_t max_gap_ns,
                    std::size_t& j) {
  if (target < fr[j].t_ns) j = i;
  while (j + 1 < fr.size() && fr[j + 1].t_ns <= target) ++j;
  return fr[j].t_ns == target || (j + 1 < fr.size() && fr[j + 1].t_ns - fr[j].t_ns <= max_gap_ns);
}

// Frame i's future at times: at(j, target) gives the ground pose at time target, frame j's when
// target is its time, else interpolated between frames j and j + 1 (position linearly,
// orientation by slerp).
template <typename GroundAt>
void sample_future(const Sequence& seq, std::size_t i, const std::vector<double>& times, double max_gap_s,
                   GroundAt&& at, bool with_yaw, std::vector<FuturePoint>& out) {
  const auto& fr = seq.frames;
  const Frame& cur = fr.at(i);
  const double c = std::cos(cur.yaw), s = std::sin(cur.yaw);
  const std::int64_t max_gap_ns = max_gap_ns_of(max_gap_s);
  out.resize(times.size());
  std::size_t j = i;
  for (std::size_t k = 0; k < times.size(); ++k) {
    FuturePoint& fp = out[k];
    fp = FuturePoint{};
    fp.t = times[k];
    const std::int64_t target = query_target(cur.t_ns, times[k]);
    if (target < cur.t_ns || !bracket(fr, i, target, max_gap_ns, j)) continue;
    ego_point(at(j, target), cur.p, c, s, with_yaw, fp);
  }
}

// The ground pose at target (see sample_future) with Eigen: quat(j) and slerp(j, w) give the
// orientations.
template <typename QuatOf, typename SlerpOf>
Ground ground_pose(const std::vector<Frame>& fr, std::size_t j, std::int64_t target, QuatOf&& quat, SlerpOf&& slerp) {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  if (fr[j].t_ns == target) {
    p = fr[j].p;
    q = quat(j);
  } else {
    const Frame& a = fr[j];
    const Frame& b = fr[j + 1];
    const double w = static_cast<double>(target - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    p = a.p + w * (b.p - a.p);
    q = slerp(j, w);
  }
  const Eigen::Vector3d fwd = q * Eigen::Vector3d::UnitX();
  return {p.x(), p.y(), fwd.x(), fwd.y()};
}

// ground_pose from frame quaternions computed on the spot (future_of, and frames a sampler has not
// prepared).
inline Ground ground_pose_of(const std::vector<Frame>& fr, std::size_t j, std::int64_t target) {
  const auto quat = [&](std::size_t k) { return frame_quat(fr[k]); };
  return ground_pose(fr, j, target, quat, [&](std::size_t k, double w) { return quat(k).slerp(w, quat(k + 1)); });
}

}  // namespace dgkit::detail
