// FutureSampler (future.hpp): future_of's points from prepared columns, Eigen's slerp and
// quaternion rotation written out operation for operation (the constant-rate path of
// sample_without_yaw is future_regular.cpp).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "dgkit/core/future.hpp"
#include "future_impl.hpp"

namespace dgkit {

namespace {

using detail::Ground;

// The forward axis of q = (x, y, z, w) on the ground, as Eigen's q * UnitX computes it:
// uv = 2 (v x UnitX), v + w uv + v x uv with v = (x, y, z). With exact_zeros the zeros of UnitX
// are multiplied in as Eigen does, which keeps the sign of a zero component (atan2 tells them
// apart); without, uv = (±0, 2 z, -2 y) gives the same numbers in fewer operations.
template <bool exact_zeros>
void forward_axis(const double* q, Ground& g) {
  if (exact_zeros) {
    const double c0 = q[1] * 0.0 - q[2] * 0.0, c1 = q[2] * 1.0 - q[0] * 0.0, c2 = q[0] * 0.0 - q[1] * 1.0;
    const double uv0 = c0 + c0, uv1 = c1 + c1, uv2 = c2 + c2;
    g.fx = (1.0 + q[3] * uv0) + (q[1] * uv2 - q[2] * uv1);
    g.fy = (0.0 + q[3] * uv1) + (q[2] * uv0 - q[0] * uv2);
  } else {
    const double uv1 = q[2] + q[2], uv2 = -(q[1] + q[1]);
    g.fx = 1.0 + (q[1] * uv2 - q[2] * uv1);
    g.fy = q[3] * uv1 - q[0] * uv2;
  }
}

// detail::ground_pose_of for prepared rows k (the frame at target or before it) and k + 1 of c:
// Eigen's slerp with the pair's angle prepared; sine(x) gives std::sin(x).
template <bool exact_zeros, typename Columns, typename SineOf>
Ground prepared_pose(const Columns& c, std::size_t k, std::int64_t target, SineOf&& sine) {
  Ground g;
  double q[4];
  if (c.t[k] == target) {
    g.px = c.x[k];
    g.py = c.y[k];
    q[0] = c.qx[k], q[1] = c.qy[k], q[2] = c.qz[k], q[3] = c.qw[k];
  } else {
    const double w = static_cast<double>(target - c.t[k]) / c.dt[k];
    g.px = c.x[k] + w * (c.x[k + 1] - c.x[k]);
    g.py = c.y[k] + w * (c.y[k + 1] - c.y[k]);
    double scale0 = 1.0 - w, scale1 = w;
    if (!c.linear[k]) {
      const double s0 = sine((1.0 - w) * c.theta[k]), s1 = sine(w * c.theta[k]);
      scale0 = s0 / c.sin_theta[k];
      scale1 = s1 / c.sin_theta[k];
    }
    if (c.d[k] < 0.0) scale1 = -scale1;
    q[0] = scale0 * c.qx[k] + scale1 * c.qx[k + 1];
    q[1] = scale0 * c.qy[k] + scale1 * c.qy[k + 1];
    q[2] = scale0 * c.qz[k] + scale1 * c.qz[k + 1];
    q[3] = scale0 * c.qw[k] + scale1 * c.qw[k + 1];
  }
  forward_axis<exact_zeros>(q, g);
  return g;
}

}  // namespace

FutureSampler::FutureSampler(const Sequence& seq, double max_gap_s) : seq_(seq), max_gap_s_(max_gap_s) {
  prepare(0, seq.frames.size());
}

FutureSampler::FutureSampler(const Sequence& seq, double max_gap_s, std::size_t first, std::size_t last,
                             double horizon_s)
    : seq_(seq), max_gap_s_(max_gap_s) {
  const auto& fr = seq.frames;
  last = std::min(last, fr.size());
  if (first >= last) return;
  // The frames the last one's future brackets: up to the first after its horizon.
  const std::int64_t reach = fr[last - 1].t_ns + static_cast<std::int64_t>(std::ceil(horizon_s * 1e9)) + 1;
  std::size_t end = last;
  while (end < fr.size() && fr[end - 1].t_ns <= reach) ++end;
  prepare(first, end);
}

void FutureSampler::prepare(std::size_t first, std::size_t end) {
  first_ = first;
  const std::size_t n = end - first;
  c_.t.resize(n);
  for (auto* v : {&c_.x, &c_.y, &c_.qx, &c_.qy, &c_.qz, &c_.qw, &c_.cos_h, &c_.sin_h}) v->resize(n);
  for (auto* v : {&c_.dt, &c_.d, &c_.theta, &c_.sin_theta}) v->assign(n ? n - 1 : 0, 0.0);
  c_.linear.assign(n ? n - 1 : 0, 1);
  const double one = 1.0 - Eigen::NumTraits<double>::epsilon();  // as Eigen's slerp
  Eigen::Quaterniond before;
  for (std::size_t k = 0; k < n; ++k) {
    const Frame& f = seq_.frames[first + k];
    const Eigen::Quaterniond q = detail::frame_quat(f);
    c_.t[k] = f.t_ns;
    c_.x[k] = f.p.x(), c_.y[k] = f.p.y();
    c_.cos_h[k] = std::cos(f.yaw), c_.sin_h[k] = std::sin(f.yaw);
    c_.qx[k] = q.x(), c_.qy[k] = q.y(), c_.qz[k] = q.z(), c_.qw[k] = q.w();
    if (k > 0) {
      const std::size_t p = k - 1;
      c_.dt[p] = static_cast<double>(c_.t[k] - c_.t[p]);
      c_.d[p] = before.dot(q);
      const double abs_d = std::abs(c_.d[p]);
      c_.linear[p] = abs_d >= one;
      if (!c_.linear[p]) {
        c_.theta[p] = std::acos(abs_d);
        c_.sin_theta[p] = std::sin(c_.theta[p]);
      }
    }
    before = q;
  }
  // One constant step, and no gap: every query time falls where the first frame's falls.
  regular_ = Regular{};
  const std::int64_t step = n >= 2 ? c_.t[1] - c_.t[0] : 0;
  regular_.rate = step > 0 && step <= detail::max_gap_ns_of(max_gap_s_);
  for (std::size_t k = 1; regular_.rate && k + 1 < n; ++k) regular_.rate = c_.t[k + 1] - c_.t[k] == step;
  regular_.dt_ns = step;
}

inline double FutureSampler::sine(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  Sine& e = sines_[(bits * 0xFF51AFD7ED558CCDULL) >> (64 - kSineBits)];
  if (!(e.x == x)) e = {x, std::sin(x)};
  return e.sin_x;
}

void FutureSampler::sample(std::size_t i, const std::vector<double>& times, std::vector<FuturePoint>& out) const {
  const auto sine = [](double x) { return std::sin(x); };
  const auto at = [&](std::size_t j, std::int64_t target) {
    return prepared(j) ? prepared_pose<true>(c_, j - first_, target, sine)
                       : detail::ground_pose_of(seq_.frames, j, target);
  };
  detail::sample_future(seq_, i, times, max_gap_s_, at, true, out);
}

void FutureSampler::sample_without_yaw(std::size_t i, const std::vector<double>& times, std::vector<FuturePoint>& out) {
  if (sines_.empty()) sines_.resize(std::size_t{1} << kSineBits);
  const auto sine = [&](double x) { return this->sine(x); };
  const auto at = [&](std::size_t j, std::int64_t target) {
    return prepared(j) ? prepared_pose<false>(c_, j - first_, target, sine)
                       : detail::ground_pose_of(seq_.frames, j, target);
  };
  detail::sample_future(seq_, i, times, max_gap_s_, at, false, out);
}

void FutureSampler::sample_without_yaw(std::size_t i, std::size_t n, const std::vector<double>& times,
                                       std::vector<FuturePoint>* out) {
  std::size_t m = 0;
  if (n >= 2 && regular_for(i, n, times)) {
    m = n - n % 2;
    sample_regular(i, m, times, out);
  }
  for (; m < n; ++m) sample_without_yaw(i + m, times, out[m]);
}

}  // namespace dgkit
