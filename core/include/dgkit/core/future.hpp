#pragma once
// The one definition of a frame's ground-truth future, shared by training and evaluation.
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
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

// The same futures for many frames of one sequence: positions, orientations and the slerp angle
// of each pair of consecutive frames are prepared once, and the output buffer is reused.
// sample() gives exactly what future_of gives.
class FutureSampler {
 public:
  FutureSampler(const Sequence& seq, double max_gap_s);
  // Prepares only the frames from `first` to those that the futures of the frames before `last`
  // reach within horizon_s (the largest query time): a sampler per stretch of frames, as parallel
  // scoring wants. Frames outside are still sampled exactly, at future_of's cost.
  FutureSampler(const Sequence& seq, double max_gap_s, std::size_t first, std::size_t last, double horizon_s);
  void sample(std::size_t i, const std::vector<double>& times, std::vector<FuturePoint>& out) const;
  // sample() without the heading angle (yaw left 0), for scoring, which needs only the unit
  // heading: x, y, valid, cos_yaw and sin_yaw are sample()'s (equal as numbers: a zero may differ
  // in sign), without an atan2 per point, and the sines of the slerps are remembered (at a
  // regular frame rate a pair's weights come back as w and 1 - w). Not const: one per thread.
  void sample_without_yaw(std::size_t i, const std::vector<double>& times, std::vector<FuturePoint>& out);
  // The same for the frames i, i + 1, ..., i + n - 1 into out[0], ..., out[n - 1]. Where the
  // prepared frames come at one constant step (simulators, fixed-rate logs), every frame meets
  // its query times at the same offsets: the brackets and weights are worked out once per query
  // time, the slerp scales once per frame pair, and two frames go through SSE2 lanes at a time.
  void sample_without_yaw(std::size_t i, std::size_t n, const std::vector<double>& times,
                          std::vector<FuturePoint>* out);

 private:
  // The prepared frames first_ + k, column by column; the pair columns (frames first_ + k and
  // first_ + k + 1) are one shorter. d, theta and sin_theta are Eigen's slerp up to its weight:
  // the dot product, and when |d| < 1 - epsilon (else linear) the angle and its sine.
  struct Columns {
    std::vector<std::int64_t> t;
    std::vector<double> x, y, qx, qy, qz, qw;     // position, orientation (quat_from_rpy)
    std::vector<double> cos_h, sin_h;             // the heading's cosine and sine (the ego frame)
    std::vector<double> dt, d, theta, sin_theta;  // pair: t[k + 1] - t[k] as a double, slerp
    std::vector<unsigned char> linear;            // pair
    std::size_t frames() const { return t.size(); }
  };
  // The query times at one constant frame step dt_ns: per query, its bracket `ahead` rows after
  // the frame (-1: before the frame), whether it falls on a frame, its weight and the indices of
  // its slerp factors 1 - w and w in factors. scales holds pair r's slerp scale for factor u
  // (sin(factor theta) / sin theta, or the factor itself where linear) at u * 2 window + r mod
  // window and again `window` further on, for the pairs from first_scaled, at most `window` of
  // them, up to scaled_rows.
  struct Regular {
    bool rate = false;  // the prepared frames are dt_ns > 0 apart, dt_ns <= the largest gap
    std::int64_t dt_ns = 0;
    std::vector<double> times;
    std::vector<std::int64_t> ahead;
    std::vector<std::uint32_t> exact, f0, f1;
    std::vector<double> w, factors, scales;
    std::size_t first_scaled = 0, scaled_rows = 0, window = 0;  // window: a power of two
  };
  // A remembered sine (x = NaN: empty), in a table of 2^kSineBits by a hash of x.
  static constexpr unsigned kSineBits = 11;
  struct Sine {
    double x = std::numeric_limits<double>::quiet_NaN();
    double sin_x = 0;
  };
  void prepare(std::size_t first, std::size_t end);
  // Frames j and j + 1 are prepared.
  bool prepared(std::size_t j) const { return j >= first_ && j + 1 < first_ + c_.frames(); }
  double sine(double x);
  // The regular path for times, when the frames i .. i + n - 1 and their futures are prepared.
  bool regular_for(std::size_t i, std::size_t n, const std::vector<double>& times);
  void scale_rows(std::size_t from, std::size_t to);
  void sample_regular(std::size_t i, std::size_t n, const std::vector<double>& times, std::vector<FuturePoint>* out);

  const Sequence& seq_;
  double max_gap_s_;
  std::size_t first_ = 0;  // c_'s row k is frame first_ + k
  Columns c_;
  Regular regular_;
  std::vector<Sine> sines_;  // sample_without_yaw's, by a hash of x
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
