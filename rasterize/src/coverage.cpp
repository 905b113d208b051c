// Exact-area coverage of convex polygons in integer fixed point (coverage.hpp).
#include "dgkit/rasterize/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dgkit::rasterize {

namespace {

constexpr int kMaxSubsamples = 16;    // CropOptions::check's limit
constexpr std::size_t kMaxLive = 64;  // edges crossing one sub-scanline (2 for a convex polygon)

// Sub-scanline k samples y = (k + 0.5) / s: the first with y >= the given one.
long first_subscanline(double y, double s);

// Nearest integer at or above t (no libm call: the baseline x86-64 target has no roundsd).
long ceil_long(double t) {
  const long c = static_cast<long>(t);
  return c + (static_cast<double>(c) < t);
}

long first_subscanline(double y, double s) { return ceil_long(y * s - 0.5); }

// row[i] = row[lo] + ... + row[i] for i in [lo, hi): coverage from its differences. An OpenMP
// scan, which GCC vectorises (-fopenmp-simd; no OpenMP runtime).
void running_sum(std::uint32_t* row, int lo, int hi) {
  std::uint32_t sum = 0;
#pragma omp simd reduction(inscan, + : sum)
  for (int u = lo; u < hi; ++u) {
    sum += row[u];
#pragma omp scan inclusive(sum)
    row[u] = sum;
  }
}

}  // namespace

void Coverage::reset(int width, int height, int subsamples) {
  subsamples_ = std::clamp(subsamples, 1, kMaxSubsamples);
  // One sub-scanline across one pixel is 255 · 64 units; a pixel 255 · 64 · subsamples, so
  // the 8-bit level is a shift when subsamples is a power of two.
  unit_int_ = 255 * 64;
  unit_ = unit_int_;
  full_ = unit_int_ * subsamples_;
  shift_ = -1;
  for (int k = 0; k <= 4; ++k)
    if (subsamples_ == 1 << k) shift_ = 6 + k;
  inv_divisor_ = 255.0f / static_cast<float>(full_);
  if (width != width_ || height != height_) {
    width_ = width;
    height_ = height;
    stride_ = width + 2;
    data_.assign(static_cast<std::size_t>(stride_) * height, 0);
    lo_.assign(static_cast<std::size_t>(height), stride_);
    hi_.assign(static_cast<std::size_t>(height), 0);
    return;
  }
  for (int v = 0; v < height_; ++v) {  // whatever was drawn and not converted
    if (lo_[v] >= hi_[v]) continue;
    std::uint32_t* row = data_.data() + static_cast<std::size_t>(v) * stride_;
    std::fill(row + lo_[v], row + hi_[v], 0u);
    lo_[v] = stride_;
    hi_[v] = 0;
  }
}

void Coverage::add_row(int v, const double* xl, const double* xr, int n) {
  // Differences along the row (unsigned: wrapping is exact while a pixel's true sum fits):
  // a span [a, b) adds its fraction p0 of pixel i0, one unit to each pixel up to i1 and the
  // fraction p1 of pixel i1, as four changes of the running sum.
  std::uint32_t* d = data_.data() + static_cast<std::size_t>(v) * stride_;
  const double w = width_;
  const auto unit = static_cast<std::uint32_t>(unit_int_);
  int lo = lo_[v], hi = hi_[v];
  for (int j = 0; j < n; ++j) {
    const double a = std::max(xl[j], 0.0), b = std::min(xr[j], w);
    if (!(a < b)) continue;
    const int i0 = static_cast<int>(a), i1 = static_cast<int>(b);
    lo = std::min(lo, i0);
    hi = std::max(hi, i1 + 2);
    if (i0 == i1) {
      const auto p = static_cast<std::uint32_t>((b - a) * unit_ + 0.5);
      d[i0] += p;
      d[i0 + 1] -= p;
      continue;
    }
    const auto p0 = static_cast<std::uint32_t>((i0 + 1 - a) * unit_ + 0.5);
    const auto p1 = static_cast<std::uint32_t>((b - i1) * unit_ + 0.5);
    d[i0] += p0;
    d[i0 + 1] += unit - p0;
    d[i1] += p1 - unit;
    d[i1 + 1] -= p1;
  }
  lo_[v] = lo;
  hi_[v] = hi;
}

void Coverage::fill_convex(const Vec2* pts, int n) {
  double ymin = pts[0].y, ymax = pts[0].y, xmin = pts[0].x, xmax = pts[0].x;
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, pts[i].y);
    ymax = std::max(ymax, pts[i].y);
    xmin = std::min(xmin, pts[i].x);
    xmax = std::max(xmax, pts[i].x);
  }
  if (ymax <= 0.0 || ymin >= height_ || xmax <= 0.0 || xmin >= width_) return;
  const double s = subsamples_;
  const long k0 = std::max(0L, first_subscanline(ymin, s));
  const long k1 = std::min(static_cast<long>(height_) * subsamples_ - 1, first_subscanline(ymax, s) - 1);
  if (k1 < k0) return;
  // Edges in canonical order (lower end first) so that an edge shared by two polygons gives
  // bit-identical crossings in both, the slope divided once; sorted by their lower end, so a
  // walk down the sub-scanlines keeps only the edges crossing the current one.
  edges_.clear();
  for (int i = 0; i < n; ++i) {
    Vec2 p = pts[i], q = pts[(i + 1) % n];
    if (p.y > q.y) std::swap(p, q);
    if (!(p.y < q.y)) continue;  // horizontal: never crossed by a sub-scanline
    edges_.push_back({p.y, q.y, p.x, (q.x - p.x) / (q.y - p.y)});
  }
  std::sort(edges_.begin(), edges_.end(), [](const ScanEdge& e, const ScanEdge& f) { return e.y0 < f.y0; });
  std::size_t next = 0, live_n = 0;
  const ScanEdge* live[kMaxLive];
  double xl[kMaxSubsamples], xr[kMaxSubsamples];
  for (long k = k0; k <= k1;) {
    const long v = k / subsamples_, end = std::min(k1 + 1, (v + 1) * subsamples_);
    for (long j = k; j < end; ++j) {
      const double y = (static_cast<double>(j) + 0.5) / s;
      while (next < edges_.size() && edges_[next].y0 <= y) {
        if (live_n < kMaxLive) live[live_n++] = &edges_[next];
        ++next;
      }
      double lo = 1e300, hi = -1e300;
      std::size_t kept = 0;
      for (std::size_t e = 0; e < live_n; ++e) {
        if (!(y < live[e]->y1)) continue;  // ended above this sub-scanline
        live[kept++] = live[e];
        const double x = live[e]->x0 + (y - live[e]->y0) * live[e]->slope;
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      live_n = kept;
      xl[j - k] = lo;
      xr[j - k] = hi;
    }
    add_row(static_cast<int>(v), xl, xr, static_cast<int>(end - k));
    k = end;
  }
}

void Coverage::fill_triangle(Vec2 a, Vec2 b, Vec2 c) {
  const int subsamples = subsamples_;
  if (a.y > b.y) std::swap(a, b);
  if (b.y > c.y) std::swap(b, c);
  if (a.y > b.y) std::swap(a, b);
  const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
  if (c.y <= 0.0 || a.y >= height_ || xmax <= 0.0 || xmin >= width_ || !(a.y < c.y)) return;
  const double s = subsamples;
  const long k0 = std::max(0L, first_subscanline(a.y, s));
  const long k1 = std::min(static_cast<long>(height_) * subsamples - 1, first_subscanline(c.y, s) - 1);
  // Lower end first, slope divided once: the crossings fill_convex computes, to the bit.
  const double long_slope = (c.x - a.x) / (c.y - a.y);
  const double ab_slope = a.y < b.y ? (b.x - a.x) / (b.y - a.y) : 0.0;
  const double bc_slope = b.y < c.y ? (c.x - b.x) / (c.y - b.y) : 0.0;
  double xl[kMaxSubsamples], xr[kMaxSubsamples];
  for (long k = k0; k <= k1;) {
    const long v = k / subsamples, end = std::min(k1 + 1, (v + 1) * subsamples);
    for (long j = k; j < end; ++j) {
      const double y = (static_cast<double>(j) + 0.5) / s;
      const double x_long = a.x + (y - a.y) * long_slope;
      const double x_short = y < b.y ? a.x + (y - a.y) * ab_slope : b.x + (y - b.y) * bc_slope;
      xl[j - k] = std::min(x_long, x_short);
      xr[j - k] = std::max(x_long, x_short);
    }
    add_row(static_cast<int>(v), xl, xr, static_cast<int>(end - k));
    k = end;
  }
}

void Coverage::line(Vec2 a, Vec2 b, double width_px) {
  const double dx = b.x - a.x, dy = b.y - a.y, l = std::sqrt(dx * dx + dy * dy);
  if (l < 1e-9) return;
  const double nx = -dy / l * 0.5 * width_px, ny = dx / l * 0.5 * width_px;
  const Vec2 q[4] = {{a.x - nx, a.y - ny}, {b.x - nx, b.y - ny}, {b.x + nx, b.y + ny}, {a.x + nx, a.y + ny}};
  fill_convex(q, 4);
}

int Coverage::at(int u, int v) const {
  const std::uint32_t* row = data_.data() + static_cast<std::size_t>(v) * stride_;
  std::uint32_t sum = 0;
  for (int i = 0; i <= u; ++i) sum += row[i];
  return std::min(static_cast<int>(sum), full_);
}

void Coverage::to_8bit(std::uint8_t* plane) {
  for (int v = 0; v < height_; ++v) {
    std::uint8_t* p = plane + static_cast<std::size_t>(v) * width_;
    const int lo = lo_[v], hi = hi_[v];
    if (lo >= hi) {
      std::memset(p, 0, static_cast<std::size_t>(width_));
      continue;
    }
    std::uint32_t* row = data_.data() + static_cast<std::size_t>(v) * stride_;
    running_sum(row, lo, hi);
    const int end = std::min(hi, width_), full = full_;
    std::memset(p, 0, static_cast<std::size_t>(lo));
    if (shift_ >= 0) {
      const int half = (1 << shift_) >> 1, sh = shift_;
      for (int u = lo; u < end; ++u) {
        const int x = std::min(static_cast<int>(row[u]), full);
        row[u] = 0;
        p[u] = static_cast<std::uint8_t>((x + half) >> sh);
      }
    } else {
      for (int u = lo; u < end; ++u) {
        const int x = std::min(static_cast<int>(row[u]), full);
        row[u] = 0;
        p[u] = static_cast<std::uint8_t>(static_cast<float>(x) * inv_divisor_ + 0.5f);
      }
    }
    for (int u = end; u < hi; ++u) row[u] = 0;
    std::memset(p + end, 0, static_cast<std::size_t>(width_ - end));
    lo_[v] = stride_;
    hi_[v] = 0;
  }
}

}  // namespace dgkit::rasterize
