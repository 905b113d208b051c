#pragma once
// One layer of a crop as exact horizontal coverage in integer fixed point
// (docs/dgraster.md#geometry-and-rasterisation).
//
// A convex polygon is sampled on `subsamples` sub-scanlines per pixel row (y = v + (k + ½)/S)
// with exact horizontal coverage: pixel (u, v) gets (1/S) Σ_k |[xl_k, xr_k) ∩ [u, u+1)|. Each
// sub-scanline's span is stored in O(1) as differences of the row's running coverage (its
// fraction of the two end pixels rounded to 1/(255·64) of a sub-scanline pixel, one unit for
// every pixel between); to_8bit sums each row once, over the columns something was drawn in
// (every other byte is zero), clamps at one full pixel, rounds to 8 bits and clears what it
// read. Integers add exactly and in any order: the output does not depend on the order the
// polygons are drawn in, disjoint polygons sharing an edge (bit-identical crossings: edges in
// canonical order) sum to full coverage without seams, and any overlap saturates at 255
// (exact while one pixel's true sum stays below 2^32 units: 65 000 fully overlapping polygons
// at 4 sub-scanlines). A rounded partial coverage is off by at most 1/256 of an 8-bit level
// per sub-scanline.
#include <cstdint>
#include <vector>

#include "dgkit/rasterize/map.hpp"

namespace dgkit::rasterize {

class Coverage {
 public:
  // Sizes the layer to width × height, sampled on `subsamples` (1..16) sub-scanlines per
  // row, and makes it empty.
  void reset(int width, int height, int subsamples);
  void fill_convex(const Vec2* pts, int n);
  // fill_convex of a triangle, bit for bit, without the edge walk: the two edges a
  // sub-scanline crosses are known from the vertices sorted by y.
  void fill_triangle(Vec2 a, Vec2 b, Vec2 c);
  // A line of the given width (px) from a to b, as a quad.
  void line(Vec2 a, Vec2 b, double width_px);
  // One pixel completely covered: 255 · 64 · subsamples units.
  int full() const { return full_; }
  // Coverage of pixel (u, v) in units of full() (0..full()), until to_8bit.
  int at(int u, int v) const;
  // Writes the layer as 8-bit coverage, round(255 × coverage), into `plane` (width × height
  // bytes, row-major, every byte written) and empties the layer.
  void to_8bit(std::uint8_t* plane);

 private:
  // Adds n sub-scanlines of row v (xl[j], xr[j]: the polygon's left and right crossing;
  // xl >= xr where one misses it).
  void add_row(int v, const double* xl, const double* xr, int n);
  struct ScanEdge {
    double y0, y1, x0, slope;
  };
  int width_ = 0, height_ = 0, stride_ = 0, subsamples_ = 1;
  int shift_ = 0;                // 8-bit level = (value + half) >> shift_, or -1: inv_divisor_
  int unit_int_ = 0, full_ = 0;  // one sub-scanline across one pixel; one pixel
  double unit_ = 0;
  float inv_divisor_ = 0;            // 8-bit level = value × 255 / full = value × inv_divisor_
  std::vector<std::uint32_t> data_;  // per row: differences of the running coverage
  std::vector<int> lo_, hi_;         // per row: the columns [lo, hi) written since the last to_8bit
  std::vector<ScanEdge> edges_;      // fill_convex's
};

}  // namespace dgkit::rasterize
