// FutureSampler's constant-rate path (future.hpp): with the prepared frames one step apart, the
// query time k of every frame falls `ahead` frames later at the same offset, so the brackets and
// weights are worked out once per query time and the slerp scales once per frame pair; the points
// are future_of's, two frames per SSE2 operation, each lane rounded as the scalar code rounds.
#include <cmath>
#include <cstddef>

#include "dgkit/core/future.hpp"
#include "future_impl.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dgkit {

namespace {

#if defined(__SSE2__)
// The most slerp scales the ring holds (32 MiB).
constexpr std::size_t kMaxScales = std::size_t{1} << 22;

// The index of v in factors, appended when new.
std::uint32_t factor_index(std::vector<double>& factors, double v) {
  for (std::size_t u = 0; u < factors.size(); ++u)
    if (factors[u] == v) return static_cast<std::uint32_t>(u);
  factors.push_back(v);
  return static_cast<std::uint32_t>(factors.size() - 1);
}

#endif

}  // namespace

bool FutureSampler::regular_for(std::size_t i, std::size_t n, const std::vector<double>& times) {
#if defined(__SSE2__)
  Regular& g = regular_;
  if (!g.rate || times.empty()) return false;
  if (g.times != times) {  // per query time: the bracket, the weight, the slerp factors
    const std::int64_t step = g.dt_ns;
    g = Regular{};
    g.rate = true;
    g.dt_ns = step;
    g.times = times;
    for (double t : times) {
      const std::int64_t offset = detail::query_target(0, t);
      const std::int64_t rem = offset >= 0 ? offset % step : 0;
      const double w = static_cast<double>(rem) / static_cast<double>(step);  // as prepared_pose
      g.ahead.push_back(offset >= 0 ? offset / step : -1);
      g.exact.push_back(rem == 0);
      g.w.push_back(w);
      g.f0.push_back(rem == 0 ? 0 : factor_index(g.factors, 1.0 - w));
      g.f1.push_back(rem == 0 ? 0 : factor_index(g.factors, w));
    }
  }
  std::size_t reach = 0;
  for (std::int64_t a : g.ahead) reach = std::max(reach, static_cast<std::size_t>(std::max<std::int64_t>(a, 0)));
  // Every lane's frame and the two frames around each of its query times are prepared.
  if (i < first_ || i - first_ + n + reach >= c_.frames()) return false;
  if (g.window < n + reach + 2) {  // a ring of the pairs a block needs, twice: any window is contiguous
    std::size_t window = 1;
    while (window < n + reach + 2) window *= 2;
    if (window * g.factors.size() > kMaxScales) return false;  // long horizons at high rates: the other path
    g.window = window;
    g.scales.assign(g.factors.size() * 2 * g.window, 0.0);
    g.first_scaled = g.scaled_rows = 0;
  }
  scale_rows(i - first_, i - first_ + n + reach);
  return true;
#else
  (void)i, (void)n, (void)times;
  return false;
#endif
}

void FutureSampler::scale_rows(std::size_t from, std::size_t to) {
  Regular& g = regular_;
  // The ring holds the pairs [max(first, scaled_rows - window), scaled_rows); else it starts again.
  if (from < std::max(g.first_scaled + g.window, g.scaled_rows) - g.window || from > g.scaled_rows)
    g.first_scaled = g.scaled_rows = from;
  const std::size_t w = g.window;
  for (std::size_t r = g.scaled_rows; r < to; ++r)
    for (std::size_t u = 0; u < g.factors.size(); ++u) {  // prepared_pose's scale0 (1 - w) and scale1 (w)
      const double scale = c_.linear[r] ? g.factors[u] : std::sin(g.factors[u] * c_.theta[r]) / c_.sin_theta[r];
      g.scales[u * 2 * w + (r & (w - 1))] = g.scales[u * 2 * w + (r & (w - 1)) + w] = scale;
    }
  g.scaled_rows = std::max(g.scaled_rows, to);
}

void FutureSampler::sample_regular(std::size_t i, std::size_t n, const std::vector<double>& times,
                                   std::vector<FuturePoint>* out) {
#if defined(__SSE2__)
  static_assert(offsetof(FuturePoint, y) == offsetof(FuturePoint, x) + sizeof(double));
  static_assert(offsetof(FuturePoint, sin_yaw) == offsetof(FuturePoint, cos_yaw) + sizeof(double));
  const Regular& g = regular_;
  const std::size_t nq = times.size(), ring = 2 * g.window;
  for (std::size_t m = 0; m < n; ++m) out[m].resize(nq);
  const auto load = [](const std::vector<double>& v, std::size_t r) { return _mm_loadu_pd(&v[r]); };
  const auto mul = [](__m128d x, __m128d y) { return _mm_mul_pd(x, y); };
  const auto add = [](__m128d x, __m128d y) { return _mm_add_pd(x, y); };
  const auto sub = [](__m128d x, __m128d y) { return _mm_sub_pd(x, y); };
  const __m128d one = _mm_set1_pd(1.0), zero = _mm_setzero_pd(), sign = _mm_set1_pd(-0.0);
  for (std::size_t m = 0; m < n; m += 2) {
    const std::size_t a = i - first_ + m;  // the lanes' frames: rows a, a + 1
    const __m128d ch = load(c_.cos_h, a), sh = load(c_.sin_h, a), nsh = _mm_xor_pd(sh, sign);
    const __m128d cx = load(c_.x, a), cy = load(c_.y, a);
    for (std::size_t k = 0; k < nq; ++k) {
      FuturePoint* fp[2] = {&out[m][k], &out[m + 1][k]};
      if (g.ahead[k] < 0) {  // before the frame
        for (FuturePoint* p : fp) *p = FuturePoint{times[k]};
        continue;
      }
      const std::size_t b = a + static_cast<std::size_t>(g.ahead[k]);  // brackets: rows b, b + 1
      __m128d px, py, qx, qy, qz, qw;
      if (g.exact[k]) {
        px = load(c_.x, b), py = load(c_.y, b);
        qx = load(c_.qx, b), qy = load(c_.qy, b), qz = load(c_.qz, b), qw = load(c_.qw, b);
      } else {  // prepared_pose: lerp and slerp at the query's weight
        const __m128d w = _mm_set1_pd(g.w[k]);
        const std::size_t at = b & (g.window - 1);  // in the ring, rows b .. b + 2 are contiguous
        const __m128d scale0 = load(g.scales, g.f0[k] * ring + at);
        const __m128d flip = _mm_and_pd(_mm_cmplt_pd(load(c_.d, b), zero), sign);
        const __m128d scale1 = _mm_xor_pd(load(g.scales, g.f1[k] * ring + at), flip);
        const auto slerp = [&](const std::vector<double>& v) {
          return add(mul(scale0, load(v, b)), mul(scale1, load(v, b + 1)));
        };
        const auto lerp = [&](const std::vector<double>& v) {
          return add(load(v, b), mul(w, sub(load(v, b + 1), load(v, b))));
        };
        px = lerp(c_.x), py = lerp(c_.y);
        qx = slerp(c_.qx), qy = slerp(c_.qy), qz = slerp(c_.qz), qw = slerp(c_.qw);
      }
      // forward_axis<false>, then detail::ego_point in each lane's frame
      const __m128d uv1 = add(qz, qz), uv2 = _mm_xor_pd(add(qy, qy), sign);
      const __m128d fx = add(one, sub(mul(qy, uv2), mul(qz, uv1))), fy = sub(mul(qw, uv1), mul(qx, uv2));
      const __m128d dx = sub(px, cx), dy = sub(py, cy);
      const __m128d hx = add(mul(ch, fx), mul(sh, fy)), hy = add(mul(nsh, fx), mul(ch, fy));
      const __m128d hn = _mm_sqrt_pd(add(mul(hx, hx), mul(hy, hy)));
      const __m128d positive = _mm_cmpgt_pd(hn, zero);
      const __m128d x = add(mul(ch, dx), mul(sh, dy)), y = add(mul(nsh, dx), mul(ch, dy));
      const __m128d cs = _mm_or_pd(_mm_and_pd(positive, _mm_div_pd(hx, hn)), _mm_andnot_pd(positive, one));
      const __m128d sn = _mm_and_pd(positive, _mm_div_pd(hy, hn));
      // Each lane's (x, y) and (cos_yaw, sin_yaw), adjacent in FuturePoint, in one store each.
      for (int l = 0; l < 2; ++l) {
        fp[l]->t = times[k], fp[l]->yaw = 0.0, fp[l]->valid = true;
        _mm_storeu_pd(&fp[l]->x, l ? _mm_unpackhi_pd(x, y) : _mm_unpacklo_pd(x, y));
        _mm_storeu_pd(&fp[l]->cos_yaw, l ? _mm_unpackhi_pd(cs, sn) : _mm_unpacklo_pd(cs, sn));
      }
    }
  }
#else
  (void)i, (void)n, (void)times, (void)out;
#endif
}

}  // namespace dgkit
