#pragma once
// The one definition of a frame's ground-truth future, shared by training and evaluation.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"

namespace dgkit {

struct FutureOptions {
  int points = 16;         // number of query times
  double horizon_s = 3.0;  // last query time; t_k = horizon * k / points, k = 1..points
  double max_gap_s = 0.3;  // a step between frames longer than this cannot be interpolated
  // Returns an empty string when valid, else a message naming the field and rule.
  std::string check() const;
};

std::vector<double> query_times(const FutureOptions& opts);

struct FuturePoint {
  double t = 0.0;        // s after the frame
  double x = 0.0;        // m, ego frame: forward (longitudinal w.r.t. the current heading)
  double y = 0.0;        // m, ego frame: left (lateral w.r.t. the current heading)
  double yaw = 0.0;      // rad, heading at that time relative to the current heading
  double cos_yaw = 1.0;  // cos(yaw), sin(yaw): the unit heading, precomputed
  double sin_yaw = 0.0;
  bool valid = false;  // false past the sequence end or inside a gap > max_gap_s
};

// Future of frame i of seq at the given query times (seconds after the frame): positions by
// linear interpolation in time, heading by slerp of the full orientation; ego frame is the
// ground-plane frame of the current pose (x along the heading, y to the left, z ignored).
std::vector<FuturePoint> future_of(const Sequence& seq, std::size_t i, const std::vector<double>& times,
                                   double max_gap_s);

// The same futures for many frames of one sequence: orientations are converted once, and the
// output buffer is reused. sample() gives exactly what future_of gives.
class FutureSampler {
 public:
  FutureSampler(const Sequence& seq, double max_gap_s);
  void sample(std::size_t i, const std::vector<double>& times, std::vector<FuturePoint>& out) const;

 private:
  const Sequence& seq_;
  double max_gap_s_;
  std::vector<Eigen::Quaterniond> q_;
};

// The vehicle's recent longitudinal acceleration (m/s²): (speed(t_i) - speed(t_i - window_s)) /
// window_s, speed interpolated linearly in time between frames. Only the past is used, as a
// vehicle's odometry gives it at prediction time. Near the sequence start the window shrinks to
// the first frame (0 at the first frame); across a gap longer than max_gap_s it ends at the gap.
double past_acceleration(const Sequence& seq, std::size_t i, double window_s, double max_gap_s);
inline constexpr double kAccelWindowS = 0.5;  // dgtrain's accel_window_s and dgeval's ca default
// "" when window_s is a valid window, else the rule it breaks ("must be in (0, 10] s").
std::string accel_window_rule(double window_s);

// The vehicle's recent motion before frame i, at the `points` times t_i - window_s * k / points
// (k = 1..points): its speed then (m/s, speeds[k-1]) and its heading change since then,
// yaw(t_i) - yaw(then) wrapped to (-pi, pi] (rad, left positive; turns[k-1]). Past frames only,
// interpolated linearly in time, as a vehicle's odometry gives them at prediction time. Where
// the sequence starts, or a gap longer than max_gap_s, comes first, the earliest frame reached
// stands in for the times before it.
void past_motion(const Sequence& seq, std::size_t i, double window_s, int points, double max_gap_s, float* speeds,
                 float* turns);
// "" when (window_s, points) are a valid history for past_motion, else "field = value: rule"
// for history_points (1..64) or history_s ((0, 10] s).
std::string history_rule(double window_s, int points);

// Split of an error vector (pred - truth, ego frame) into the component along and across the
// ground-truth heading at that point (point.yaw): {longitudinal, lateral}.
struct LonLat {
  double lon = 0.0;
  double lat = 0.0;
};
LonLat split_along_heading(double ex, double ey, double heading);

// Turn class of a frame's ground-truth future: "left", "right" or "straight" from the heading
// change at the last valid point (|yaw| above threshold_rad); "unknown" when no point is
// valid. dgeval --by turn and dgtrain's turn balancing use this one rule.
std::string turn_class(const std::vector<FuturePoint>& future, double threshold_rad);
constexpr double kTurnThresholdRad = 0.2618;  // 15 degrees, dgeval's --turn-deg default

}  // namespace dgkit
