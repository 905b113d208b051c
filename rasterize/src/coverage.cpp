// Exact-area coverage of convex polygons in integer fixed point (coverage.hpp).
#include "dgkit/rasterize/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dgkit::rasterize {

static_assert(std::endian::native == std::endian::little,
              "for_each_touched reads eight flags as one little-endian word");

namespace {

constexpr int kMaxSubsamples = 16;         // CropOptions::check's limit
constexpr std::uint32_t kUnit = 255 * 64;  // one sub-scanline across one pixel

// A crossing at x in [0, width]: the column i it falls in and the part f of that pixel right
// of it (kUnit = the whole pixel), from x in fixed point rounded once (below 2^32 for every
// width CropOptions allows).
struct Step {
  int i;
  std::uint32_t f;
};
// Marks the blocks of columns i and i + 1 as written (plain byte stores: no read-modify-write
// for consecutive crossings to wait on).
void touch(std::uint8_t* flags, int i) {
  const auto u = static_cast<unsigned>(i);
  flags[u / Coverage::kBlock] = 1;
  flags[(u + 1) / Coverage::kBlock] = 1;
}

Step step_at(double x) {
  const auto fixed = static_cast<std::uint32_t>(x * kUnit + 0.5);
  const std::uint32_t i = fixed / kUnit;
  return {static_cast<int>(i), (i + 1) * kUnit - fixed};
}

// Sub-scanline k samples y = (k + 0.5) / s: the first with y >= the given one.
long first_subscanline(double y, double s);

// Nearest integer at or above t (no libm call: the baseline x86-64 target has no roundsd).
long ceil_long(double t) {
  const long c = static_cast<long>(t);
  return c + (static_cast<double>(c) < t);
}

long first_subscanline(double y, double s) { return ceil_long(y * s - 0.5); }

// The y of sub-scanline k, (k + 0.5) / s, as every crossing computes it (times 1 / s: exact
// for the powers of two, within an ulp otherwise, and the same bits everywhere).
double subscanline_y(long k, double inv_s) { return (static_cast<double>(k) + 0.5) * inv_s; }

}  // namespace

void Coverage::reset(int width, int height, int subsamples) {
  subsamples_ = std::clamp(subsamples, 1, kMaxSubsamples);
  // One sub-scanline across one pixel is 255 · 64 units; a pixel 255 · 64 · subsamples, so
  // the 8-bit level is a shift when subsamples is a power of two.
  full_ = static_cast<int>(kUnit) * subsamples_;
  shift_ = -1;
  for (int k = 0; k <= 4; ++k)
    if (subsamples_ == 1 << k) shift_ = 6 + k;
  inv_divisor_ = 255.0f / static_cast<float>(full_);
  if (width != width_ || height != height_) {
    width_ = width;
    height_ = height;
    blocks_ = (width + 2 + kBlock - 1) / kBlock;  // room for the differences at width, width + 1
    stride_ = blocks_ * kBlock;
    flags_ = (blocks_ + 7) / 8 * 8;
    data_.assign(static_cast<std::size_t>(stride_) * height, 0);
    touched_.assign(static_cast<std::size_t>(flags_) * height, 0);
    dirty_ = false;
    return;
  }
  if (!dirty_) return;
  dirty_ = false;
  for (int v = 0; v < height_; ++v)  // whatever was drawn and not converted
    for_each_touched(
        v, [&](int b) { std::fill_n(data_.data() + static_cast<std::size_t>(v) * stride_ + b * kBlock, kBlock, 0u); });
}

void Coverage::add_row(int v, const double* xl, const double* xr, int n) {
  // Differences along the row (unsigned: wrapping is exact while a pixel's true sum fits):
  // a span [a, b) is step(a) - step(b), step(x) adding the fraction f of pixel i = floor(x)
  // right of x and one unit to every pixel after it, as two changes of the running sum. The
  // same rounding as add_outline_edge's crossings, so a span equals the two crossings that
  // bound it.
  std::uint32_t* d = data_.data() + static_cast<std::size_t>(v) * stride_;
  std::uint8_t* flags = flags_of(v);
  const double w = width_;
  for (int j = 0; j < n; ++j) {
    const double a = std::max(xl[j], 0.0), b = std::min(xr[j], w);
    if (!(a < b)) continue;
    const Step s0 = step_at(a), s1 = step_at(b);
    touch(flags, s0.i);
    touch(flags, s1.i);
    d[s0.i] += s0.f;
    d[s0.i + 1] += kUnit - s0.f;
    d[s1.i] -= s1.f;
    d[s1.i + 1] -= kUnit - s1.f;
  }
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
  const double s = subsamples_, inv_s = 1.0 / s;
  const long k0 = std::max(0L, first_subscanline(ymin, s));
  const long k1 = std::min(static_cast<long>(height_) * subsamples_ - 1, first_subscanline(ymax, s) - 1);
  if (k1 < k0) return;
  // Two chains from the top vertex down to the bottom one, one each way round; on every
  // sub-scanline one edge of each crosses (the polygon is convex). Edges in canonical order
  // (lower end first) so that an edge shared by two polygons gives bit-identical crossings in
  // both, the slope divided once, each crossing the sub-scanlines [first_subscanline(y0),
  // first_subscanline(y1)), so that edges meeting at a vertex share none.
  int top = 0, bottom = 0;
  for (int i = 1; i < n; ++i) {
    if (pts[i].y < pts[top].y) top = i;
    if (pts[i].y > pts[bottom].y) bottom = i;
  }
  struct Chain {
    int at, step;
    ScanEdge e;
  };
  const auto advance = [&](Chain& c) {  // to the chain's next edge that is not horizontal
    while (c.at != bottom) {
      const Vec2 p = pts[c.at];
      c.at = (c.at + c.step + n) % n;
      const Vec2 q = pts[c.at];
      if (!(p.y < q.y)) continue;
      c.e = {p.y, p.x, (q.x - p.x) / (q.y - p.y), first_subscanline(p.y, s), first_subscanline(q.y, s)};
      return true;
    }
    return false;
  };
  Chain a{top, 1, {}}, b{top, -1, {}};
  bool live_a = advance(a), live_b = advance(b);
  double xl[kMaxSubsamples], xr[kMaxSubsamples];
  for (long k = k0; k <= k1;) {
    const long v = k / subsamples_, end = std::min(k1 + 1, (v + 1) * subsamples_);
    for (long j = k; j < end; ++j) {
      while (live_a && j >= a.e.k1) live_a = advance(a);
      while (live_b && j >= b.e.k1) live_b = advance(b);
      if (!live_a || !live_b) {  // below the last edge (rounding at the bottom vertex)
        xl[j - k] = 1.0;
        xr[j - k] = 0.0;
        continue;
      }
      const double y = subscanline_y(j, inv_s);
      const double xa = a.e.x0 + (y - a.e.y0) * a.e.slope, xb = b.e.x0 + (y - b.e.y0) * b.e.slope;
      xl[j - k] = std::min(xa, xb);
      xr[j - k] = std::max(xa, xb);
    }
    add_row(static_cast<int>(v), xl, xr, static_cast<int>(end - k));
    k = end;
  }
}

template <class F>
void Coverage::scan_triangle(Vec2 a, Vec2 b, Vec2 c, F&& row) const {
  const int subsamples = subsamples_;
  if (a.y > b.y) std::swap(a, b);
  if (b.y > c.y) std::swap(b, c);
  if (a.y > b.y) std::swap(a, b);
  const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
  if (c.y <= 0.0 || a.y >= height_ || xmax <= 0.0 || xmin >= width_ || !(a.y < c.y)) return;
  const double s = subsamples, inv_s = 1.0 / s;
  const long k0 = std::max(0L, first_subscanline(a.y, s));
  const long k1 = std::min(static_cast<long>(height_) * subsamples - 1, first_subscanline(c.y, s) - 1);
  const long kb = first_subscanline(b.y, s);  // the first sub-scanline b-c crosses
  // Lower end first, slope divided once: the crossings fill_convex computes, to the bit.
  const double long_slope = (c.x - a.x) / (c.y - a.y);
  const double ab_slope = a.y < b.y ? (b.x - a.x) / (b.y - a.y) : 0.0;
  const double bc_slope = b.y < c.y ? (c.x - b.x) / (c.y - b.y) : 0.0;
  double xl[kMaxSubsamples], xr[kMaxSubsamples];
  for (long k = k0; k <= k1;) {
    const long v = k / subsamples, end = std::min(k1 + 1, (v + 1) * subsamples);
    for (long j = k; j < end; ++j) {
      const double y = subscanline_y(j, inv_s);
      const double x_long = a.x + (y - a.y) * long_slope;
      const double x_short = j < kb ? a.x + (y - a.y) * ab_slope : b.x + (y - b.y) * bc_slope;
      xl[j - k] = std::min(x_long, x_short);
      xr[j - k] = std::max(x_long, x_short);
    }
    row(static_cast<int>(v), xl, xr, static_cast<int>(end - k));
    k = end;
  }
}

void Coverage::fill_triangle(Vec2 a, Vec2 b, Vec2 c) {
  scan_triangle(a, b, c, [this](int v, const double* xl, const double* xr, int n) { add_row(v, xl, xr, n); });
}

void Coverage::add_left_border(Vec2 a, Vec2 b, Vec2 c) {
  // step(0) for every sub-scanline on which the triangle covers the layer's left side: what the
  // triangle's crossings at x <= 0 add to the row (fill_triangle clamps them to 0).
  scan_triangle(a, b, c, [this](int v, const double* xl, const double* xr, int n) {
    std::uint32_t* d = data_.data() + static_cast<std::size_t>(v) * stride_;
    for (int j = 0; j < n; ++j)
      if (xl[j] <= 0.0 && xr[j] > 0.0) {
        d[0] += kUnit;
        touch(flags_of(v), 0);
      }
  });
}

void Coverage::add_outline_edge(Vec2 p, Vec2 q) {
  // Pointing down (+y) the surface is on its right: the edge starts coverage (+step), pointing
  // up it ends it (-step).
  const bool starts = q.y > p.y;
  if (!starts) std::swap(p, q);
  if (!(p.y < q.y) || q.y <= 0.0 || p.y >= height_ || std::max(p.x, q.x) <= 0.0 || std::min(p.x, q.x) >= width_) return;
  const double s = subsamples_, inv_s = 1.0 / s, w = width_;
  const long k0 = std::max(0L, first_subscanline(p.y, s));
  const long k1 = std::min(static_cast<long>(height_) * subsamples_, first_subscanline(q.y, s));
  const double slope = (q.x - p.x) / (q.y - p.y);
  for (long k = k0; k < k1;) {  // row by row
    const long v = k / subsamples_, end = std::min(k1, (v + 1) * subsamples_);
    std::uint32_t* d = data_.data() + static_cast<std::size_t>(v) * stride_;
    std::uint8_t* flags = flags_of(static_cast<int>(v));
    for (; k < end; ++k) {
      const double y = subscanline_y(k, inv_s);
      const double x = p.x + (y - p.y) * slope;
      if (!(x > 0.0 && x < w)) continue;  // at or left of 0: add_left_border; at or right of w: unseen
      const Step st = step_at(x);
      if (starts) {
        d[st.i] += st.f;
        d[st.i + 1] += kUnit - st.f;
      } else {
        d[st.i] -= st.f;
        d[st.i + 1] -= kUnit - st.f;
      }
      touch(flags, st.i);
    }
  }
}

// A rectangle as the intersection of two slabs: between the parallel lines through side0 and
// side1 (x = side + (y - side.y) · side_slope, unless parallel to the sub-scanlines), and
// between those through end0 and end1; its bounding box.
struct Coverage::Slabs {
  Vec2 side0, side1;
  double side_slope;
  bool sides;
  Vec2 end0, end1;
  double end_slope;
  bool ends;
  double xmin, xmax, ymin, ymax;
};

[[gnu::always_inline]] inline void Coverage::fill_slabs(const Slabs& slabs) {
  const Slabs sl = slabs;  // a local copy: add_row's stores cannot change it
  // On each sub-scanline the span is the intersection of the two slabs' intervals. A slab
  // parallel to the sub-scanlines bounds y alone, which the rectangle's y extent already does.
  if (sl.ymax <= 0.0 || sl.ymin >= height_ || sl.xmax <= 0.0 || sl.xmin >= width_) return;
  const double s = subsamples_, inv_s = 1.0 / s;
  const long k0 = std::max(0L, first_subscanline(sl.ymin, s));
  const long k1 = std::min(static_cast<long>(height_) * subsamples_ - 1, first_subscanline(sl.ymax, s) - 1);
  double xl[kMaxSubsamples], xr[kMaxSubsamples];
  for (long k = k0; k <= k1;) {
    const long v = k / subsamples_, end = std::min(k1 + 1, (v + 1) * subsamples_);
    for (long j = k; j < end; ++j) {
      const double y = subscanline_y(j, inv_s);
      double lo = sl.xmin, hi = sl.xmax;
      if (sl.sides) {
        const double p = sl.side0.x + (y - sl.side0.y) * sl.side_slope;
        const double q = sl.side1.x + (y - sl.side1.y) * sl.side_slope;
        lo = std::max(lo, std::min(p, q));
        hi = std::min(hi, std::max(p, q));
      }
      if (sl.ends) {
        const double p = sl.end0.x + (y - sl.end0.y) * sl.end_slope, q = sl.end1.x + (y - sl.end1.y) * sl.end_slope;
        lo = std::max(lo, std::min(p, q));
        hi = std::min(hi, std::max(p, q));
      }
      xl[j - k] = lo;
      xr[j - k] = hi;
    }
    add_row(static_cast<int>(v), xl, xr, static_cast<int>(end - k));
    k = end;
  }
}

void Coverage::line(Vec2 a, Vec2 b, double width_px) {
  const double dx = b.x - a.x, dy = b.y - a.y, l = std::sqrt(dx * dx + dy * dy);
  if (l < 1e-9) return;
  const double nx = -dy / l * 0.5 * width_px, ny = dx / l * 0.5 * width_px;
  fill_slabs({{a.x - nx, a.y - ny},
              {a.x + nx, a.y + ny},
              dy != 0.0 ? dx / dy : 0.0,
              dy != 0.0,
              a,
              b,
              ny != 0.0 ? nx / ny : 0.0,
              ny != 0.0,
              std::min({a.x - nx, a.x + nx, b.x - nx, b.x + nx}),
              std::max({a.x - nx, a.x + nx, b.x - nx, b.x + nx}),
              std::min({a.y - ny, a.y + ny, b.y - ny, b.y + ny}),
              std::max({a.y - ny, a.y + ny, b.y - ny, b.y + ny})});
}

void Coverage::fill_rectangle(const Vec2* q) {
  const double dx = q[1].x - q[0].x, dy = q[1].y - q[0].y, ex = q[3].x - q[0].x, ey = q[3].y - q[0].y;
  fill_slabs({q[0], q[3], dy != 0.0 ? dx / dy : 0.0, dy != 0.0, q[0], q[1], ey != 0.0 ? ex / ey : 0.0, ey != 0.0,
              std::min({q[0].x, q[1].x, q[2].x, q[3].x}), std::max({q[0].x, q[1].x, q[2].x, q[3].x}),
              std::min({q[0].y, q[1].y, q[2].y, q[3].y}), std::max({q[0].y, q[1].y, q[2].y, q[3].y})});
}

int Coverage::at(int u, int v) const {
  const std::uint32_t* row = data_.data() + static_cast<std::size_t>(v) * stride_;
  std::uint32_t sum = 0;
  for (int i = 0; i <= u; ++i) sum += row[i];
  return std::clamp(static_cast<int>(sum), 0, full_);
}

std::uint8_t Coverage::level(std::int32_t value) const {
  const int x = std::clamp(static_cast<int>(value), 0, full_);
  if (shift_ >= 0) return static_cast<std::uint8_t>((x + ((1 << shift_) >> 1)) >> shift_);
  return static_cast<std::uint8_t>(static_cast<float>(x) * inv_divisor_ + 0.5f);
}

std::int32_t Coverage::convert_block(std::uint32_t* d, std::int32_t carry, std::uint8_t* out) const {
#if defined(__SSE2__)
  if (shift_ >= 0) {
    // Four running sums of four (two shifted adds each), then round, shift and saturate to
    // 8 bits: packs (to int16) and packus (to uint8) clamp to [0, 255] as level does while a
    // value stays below 2^31 - 2^shift_.
    __m128i c = _mm_set1_epi32(carry);
    const __m128i half = _mm_set1_epi32((1 << shift_) >> 1);
    const __m128i sh = _mm_cvtsi32_si128(shift_);
    __m128i y[4];
    for (int q = 0; q < 4; ++q) {
      auto* p = reinterpret_cast<__m128i*>(d + 4 * q);
      __m128i x = _mm_loadu_si128(p);
      x = _mm_add_epi32(x, _mm_slli_si128(x, 4));
      x = _mm_add_epi32(x, _mm_slli_si128(x, 8));
      x = _mm_add_epi32(x, c);
      c = _mm_shuffle_epi32(x, 0xFF);
      _mm_storeu_si128(p, _mm_setzero_si128());
      y[q] = _mm_sra_epi32(_mm_add_epi32(x, half), sh);
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out),
                     _mm_packus_epi16(_mm_packs_epi32(y[0], y[1]), _mm_packs_epi32(y[2], y[3])));
    return _mm_cvtsi128_si32(c);
  }
#endif
  auto sum = static_cast<std::uint32_t>(carry);
  for (int u = 0; u < kBlock; ++u) {
    sum += d[u];
    d[u] = 0;
    out[u] = level(static_cast<std::int32_t>(sum));
  }
  return static_cast<std::int32_t>(sum);
}

void Coverage::to_8bit(std::uint8_t* plane) {
  dirty_ = false;
  // Row by row: a block nothing was written in has the running sum it starts with throughout
  // (one byte value, a memset), a touched one is summed, converted and cleared.
  std::uint8_t block[kBlock];
  for (int v = 0; v < height_; ++v) {
    std::uint8_t* p = plane + static_cast<std::size_t>(v) * width_;
    std::uint32_t* row = data_.data() + static_cast<std::size_t>(v) * stride_;
    std::int32_t carry = 0;
    int col = 0;  // columns [0, col) are written
    for_each_touched(v, [&](int b) {
      const int start = b * kBlock;
      if (start > col) std::memset(p + col, level(carry), static_cast<std::size_t>(std::min(start, width_) - col));
      const int n = std::max(0, std::min(kBlock, width_ - start));
      if (n == kBlock) {
        carry = convert_block(row + start, carry, p + start);
      } else {
        carry = convert_block(row + start, carry, block);
        std::memcpy(p + start, block, static_cast<std::size_t>(n));
      }
      col = std::min(start + kBlock, width_);
    });
    if (col < width_) std::memset(p + col, level(carry), static_cast<std::size_t>(width_ - col));
  }
}

}  // namespace dgkit::rasterize
