#include "dgkit/core/future.hpp"

#include <algorithm>
#include <cmath>

#include "dgkit/core/pose.hpp"

namespace dgkit {

std::string FutureOptions::check() const {
  if (points < 1 || points > 10000)
    return "future points must be in 1..10000, got " + std::to_string(points);
  if (!(horizon_s > 0.0) || !std::isfinite(horizon_s) || horizon_s > 3600.0)
    return "future horizon must be in (0, 3600] s";
  if (!(max_gap_s > 0.0) || !std::isfinite(max_gap_s))
    return "future max gap must be a positive number of seconds";
  return {};
}

std::vector<double> query_times(const FutureOptions& opts) {
  std::vector<double> t(static_cast<std::size_t>(opts.points));
  for (int k = 1; k <= opts.points; ++k)
    t[static_cast<std::size_t>(k - 1)] = opts.horizon_s * k / opts.points;
  return t;
}

std::vector<FuturePoint> future_of(const Sequence& seq, std::size_t i,
                                   const std::vector<double>& times, double max_gap_s) {
  const auto& fr = seq.frames;
  const Frame& cur = fr.at(i);
  const double yaw0 = cur.yaw;
  const double c = std::cos(yaw0), s = std::sin(yaw0);
  const auto max_gap_ns = static_cast<std::int64_t>(std::llround(max_gap_s * 1e9));
  std::vector<FuturePoint> out;
  out.reserve(times.size());
  std::size_t j = i;  // bracket start, advanced monotonically for sorted query times
  for (double t : times) {
    FuturePoint fp;
    fp.t = t;
    const std::int64_t target = cur.t_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    if (target < cur.t_ns) {
      out.push_back(fp);
      continue;
    }
    if (target < fr[j].t_ns) j = i;
    while (j + 1 < fr.size() && fr[j + 1].t_ns <= target) ++j;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
    if (fr[j].t_ns == target) {
      p = fr[j].p;
      q = quat_from_rpy(fr[j].roll, fr[j].pitch, fr[j].yaw);
    } else if (j + 1 < fr.size() && fr[j + 1].t_ns - fr[j].t_ns <= max_gap_ns) {
      const Frame& a = fr[j];
      const Frame& b = fr[j + 1];
      const double w =
          static_cast<double>(target - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
      p = a.p + w * (b.p - a.p);
      q = quat_from_rpy(a.roll, a.pitch, a.yaw)
              .slerp(w, quat_from_rpy(b.roll, b.pitch, b.yaw))
              .normalized();
    } else {
      out.push_back(fp);  // past the sequence end or inside a gap
      continue;
    }
    const double dx = p.x() - cur.p.x();
    const double dy = p.y() - cur.p.y();
    fp.x = c * dx + s * dy;
    fp.y = -s * dx + c * dy;
    fp.yaw = wrap_angle(heading_of(q) - yaw0);
    fp.valid = true;
    out.push_back(fp);
  }
  return out;
}

LonLat split_along_heading(double ex, double ey, double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  return {c * ex + s * ey, -s * ex + c * ey};
}

}  // namespace dgkit
