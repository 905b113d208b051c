#include "dgkit/core/future.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "future_impl.hpp"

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

std::vector<FuturePoint> future_of(const Sequence& seq, std::size_t i, const std::vector<double>& times,
                                   double max_gap_s) {
  std::vector<FuturePoint> out;
  detail::sample_future(
      seq, i, times, max_gap_s,
      [&](std::size_t j, std::int64_t target) { return detail::ground_pose_of(seq.frames, j, target); }, true, out);
  return out;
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
