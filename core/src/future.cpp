#include "dgkit/core/future.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit {

std::string FutureOptions::check() const {
  if (points < 1 || points > 10000) return "future points must be in 1..10000, got " + std::to_string(points);
  if (!(horizon_s > 0.0) || !std::isfinite(horizon_s) || horizon_s > 3600.0)
    return "future horizon must be in (0, 3600] s";
  if (!(max_gap_s > 0.0) || !std::isfinite(max_gap_s)) return "future max gap must be a positive number of seconds";
  return {};
}

std::vector<double> query_times(const FutureOptions& opts) {
  std::vector<double> t(static_cast<std::size_t>(opts.points));
  for (int k = 1; k <= opts.points; ++k) t[static_cast<std::size_t>(k - 1)] = opts.horizon_s * k / opts.points;
  return t;
}

namespace {

// The one implementation behind future_of and FutureSampler; quat(j) gives frame j's orientation.
template <typename QuatOf>
void sample_future(const Sequence& seq, std::size_t i, const std::vector<double>& times, double max_gap_s,
                   QuatOf&& quat, std::vector<FuturePoint>& out) {
  const auto& fr = seq.frames;
  const Frame& cur = fr.at(i);
  const double yaw0 = cur.yaw;
  const double c = std::cos(yaw0), s = std::sin(yaw0);
  const auto max_gap_ns = static_cast<std::int64_t>(std::llround(max_gap_s * 1e9));
  out.clear();
  out.reserve(times.size());
  std::size_t j = i;  // bracket start, advanced monotonically for sorted query times
  for (double t : times) {
    FuturePoint fp;
    fp.t = t;
    const std::int64_t target =
        cur.t_ns + static_cast<std::int64_t>(t >= 0 ? t * 1e9 + 0.5 : t * 1e9 - 0.5);  // rounded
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
      q = quat(j);
    } else if (j + 1 < fr.size() && fr[j + 1].t_ns - fr[j].t_ns <= max_gap_ns) {
      const Frame& a = fr[j];
      const Frame& b = fr[j + 1];
      const double w = static_cast<double>(target - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
      p = a.p + w * (b.p - a.p);
      q = quat(j).slerp(w, quat(j + 1));
    } else {
      out.push_back(fp);  // past the sequence end or inside a gap
      continue;
    }
    const double dx = p.x() - cur.p.x();
    const double dy = p.y() - cur.p.y();
    fp.x = c * dx + s * dy;
    fp.y = -s * dx + c * dy;
    // Forward axis of q on the ground, rotated into the ego frame.
    const Eigen::Vector3d fwd = q * Eigen::Vector3d::UnitX();
    const double hx = c * fwd.x() + s * fwd.y(), hy = -s * fwd.x() + c * fwd.y();
    const double hn = std::sqrt(hx * hx + hy * hy);
    fp.yaw = std::atan2(hy, hx);
    fp.cos_yaw = hn > 0 ? hx / hn : 1.0;
    fp.sin_yaw = hn > 0 ? hy / hn : 0.0;
    fp.valid = true;
    out.push_back(fp);
  }
}

}  // namespace

std::vector<FuturePoint> future_of(const Sequence& seq, std::size_t i, const std::vector<double>& times,
                                   double max_gap_s) {
  std::vector<FuturePoint> out;
  sample_future(
      seq, i, times, max_gap_s,
      [&](std::size_t j) {
        const Frame& f = seq.frames[j];
        return quat_from_rpy(f.roll, f.pitch, f.yaw);
      },
      out);
  return out;
}

FutureSampler::FutureSampler(const Sequence& seq, double max_gap_s) : seq_(seq), max_gap_s_(max_gap_s) {
  q_.reserve(seq.frames.size());
  for (const Frame& f : seq.frames) q_.push_back(quat_from_rpy(f.roll, f.pitch, f.yaw));
}

void FutureSampler::sample(std::size_t i, const std::vector<double>& times, std::vector<FuturePoint>& out) const {
  sample_future(
      seq_, i, times, max_gap_s_, [&](std::size_t j) { return q_[j]; }, out);
}

std::string accel_window_rule(double window_s) {
  return window_s > 0 && window_s <= 10 ? std::string() : "must be in (0, 10] s";
}

namespace {

struct PastState {
  double speed, yaw;
  std::int64_t t_ns;  // `at`, or the time of the frame that stands in for it
};

// The state at time `at` (before frame i's), walking j back from the earliest frame reached so
// far while frames are newer than `at` and no gap over max_gap_s intervenes: interpolated
// linearly inside [j, j+1], else frame j's own (the sequence start or a gap came first).
PastState state_at(const std::vector<Frame>& f, std::size_t i, std::int64_t at, double max_gap_s, std::size_t& j) {
  while (j > 0 && f[j].t_ns > at && double(f[j].t_ns - f[j - 1].t_ns) * 1e-9 <= max_gap_s) --j;
  if (!(f[j].t_ns < at && j < i)) return {f[j].speed, f[j].yaw, f[j].t_ns};
  const double w = double(at - f[j].t_ns) / double(f[j + 1].t_ns - f[j].t_ns);
  return {f[j].speed + w * (f[j + 1].speed - f[j].speed), f[j].yaw + w * wrap_angle(f[j + 1].yaw - f[j].yaw), at};
}

}  // namespace

double past_acceleration(const Sequence& seq, std::size_t i, double window_s, double max_gap_s) {
  const auto& f = seq.frames;
  if (i >= f.size() || i == 0 || !(window_s > 0)) return 0.0;
  const std::int64_t t0 = f[i].t_ns;
  std::size_t j = i;
  const PastState then = state_at(f, i, t0 - std::int64_t(window_s * 1e9), max_gap_s, j);
  if (then.t_ns >= t0) return 0.0;
  return (f[i].speed - then.speed) / (double(t0 - then.t_ns) * 1e-9);
}

std::string history_rule(double window_s, int points) {
  if (!(points >= 1 && points <= 64)) return "history_points = " + std::to_string(points) + ": must be in 1..64";
  if (!(window_s > 0 && window_s <= 10))
    return "history_s = " + text::format_double(window_s) + ": must be in (0, 10] s";
  return {};
}

void past_motion(const Sequence& seq, std::size_t i, double window_s, int points, double max_gap_s, float* speeds,
                 float* turns) {
  const auto& f = seq.frames;
  if (i >= f.size())
    throw std::out_of_range("past_motion: frame " + std::to_string(i) + " of " + std::to_string(f.size()));
  std::size_t j = i;  // the earliest frame reached: the lags only grow
  for (int k = 1; k <= points; ++k) {
    const std::int64_t at = f[i].t_ns - std::int64_t(std::llround(window_s * 1e9 * k / points));
    const PastState then = state_at(f, i, at, max_gap_s, j);
    speeds[k - 1] = float(then.speed);
    turns[k - 1] = float(wrap_angle(f[i].yaw - then.yaw));
  }
}

LonLat split_along_heading(double ex, double ey, double heading) {
  const double c = std::cos(heading), s = std::sin(heading);
  return {c * ex + s * ey, -s * ex + c * ey};
}

std::string turn_class(const std::vector<FuturePoint>& future, double threshold_rad) {
  for (auto it = future.rbegin(); it != future.rend(); ++it) {
    if (!it->valid) continue;
    if (it->yaw > threshold_rad) return "left";
    if (it->yaw < -threshold_rad) return "right";
    return "straight";
  }
  return "unknown";
}

}  // namespace dgkit
