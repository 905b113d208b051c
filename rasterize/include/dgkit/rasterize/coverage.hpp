#pragma once
// One layer of a crop as exact horizontal coverage in integer fixed point
// (docs/dgraster.md#geometry-and-rasterisation).
//
// A convex polygon is sampled on `subsamples` sub-scanlines per pixel row (y = v + (k + ½)/S)
// with exact horizontal coverage: pixel (u, v) gets (1/S) Σ_k |[xl_k, xr_k) ∩ [u, u+1)|. Each
// sub-scanline's span is stored in O(1) as differences of the row's running coverage (its
// fraction of the two end pixels rounded to 1/(255·64) of a sub-scanline pixel, one unit for
// every pixel between); to_8bit sums each row once, in blocks of 16 columns, skipping the
// blocks nothing was written in (the running sum is constant across them), clamps to [0, one
// full pixel], rounds to 8 bits and clears what it read. Integers add exactly and in any order: the output does not
// depend on the order the polygons are drawn in, disjoint polygons sharing an edge (bit-identical crossings: edges in
// canonical order, each crossing the sub-scanlines from first_subscanline of its lower end to
// that of its upper end) sum to full coverage without seams, and any overlap saturates at 255
// (exact while one pixel's true sum stays below 2^31 units: 32 000 fully overlapping polygons
// at 4 sub-scanlines). A rounded partial coverage is off by at most 1/256 of an 8-bit level
// per sub-scanline.
//
// A span [a, b) is step(a) - step(b), so a set of disjoint triangles can be drawn from its
// outline instead (triangle_outline, surface.hpp: the edges no two triangles share):
// add_outline_edge adds each crossing inside the layer once, signed by the edge's direction,
// and add_left_border the crossings at or left of column 0 as the triangles reaching it cover
// that side. Shared edges would add equal and opposite steps, so the result is fill_triangle's
// of every triangle, at about half the work (one crossing a sub-scanline instead of two per
// triangle, none for the edges inside the surface).
#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "dgkit/map/graph.hpp"

namespace dgkit::rasterize {

// The road map's types, as the drawing uses them (dgkit/map).
using map::Vec2;

class Coverage {
 public:
  static constexpr int kBlock = 16;  // columns one "touched" flag of to_8bit stands for
  // Sizes the layer to width × height, sampled on `subsamples` (1..16) sub-scanlines per
  // row, and makes it empty.
  void reset(int width, int height, int subsamples);
  // A convex polygon (either orientation; n >= 1), walked down its two chains from the top
  // vertex.
  void fill_convex(const Vec2* pts, int n);
  // fill_convex of a triangle, bit for bit, without the chain walk: the two edges a
  // sub-scanline crosses are known from the vertices sorted by y.
  void fill_triangle(Vec2 a, Vec2 b, Vec2 c);
  // One directed edge of an outline (pixel coordinates, the surface on its right as seen
  // pointing down the image, i.e. a counter-clockwise world outline after the crop's flip).
  void add_outline_edge(Vec2 p, Vec2 q);
  // What triangle abc adds at column 0 where it covers the layer's left side (every triangle
  // of the outline's surface that reaches x <= 0 and x > 0).
  void add_left_border(Vec2 a, Vec2 b, Vec2 c);
  // A rectangle (q[0..3] in order around it): fill_convex's coverage of it within rounding,
  // each sub-scanline's span from the rectangle's two slabs instead of its chains.
  void fill_rectangle(const Vec2* q);
  // A line of the given width (px) from a to b, as a rectangle.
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
  struct Slabs;  // a rectangle as two slabs (coverage.cpp)
  void fill_slabs(const Slabs& slabs);
  // Calls row(v, xl, xr, n) for the sub-scanlines of each row the triangle crosses.
  template <class F>
  void scan_triangle(Vec2 a, Vec2 b, Vec2 c, F&& row) const;
  struct ScanEdge {
    double y0, x0, slope;
    long k0, k1;  // the sub-scanlines [k0, k1) it crosses
  };
  // The flags of row v's blocks; marks the layer as drawn in.
  std::uint8_t* flags_of(int v) {
    dirty_ = true;
    return touched_.data() + static_cast<std::size_t>(v) * flags_;
  }
  // Calls f(block) for the touched blocks of row v, left to right, and unmarks them (eight
  // flags at a time: most rows have a few).
  template <class F>
  void for_each_touched(int v, F&& f) {
    std::uint8_t* m = touched_.data() + static_cast<std::size_t>(v) * flags_;
    for (int w = 0; w < flags_; w += 8) {
      std::uint64_t bits;
      std::memcpy(&bits, m + w, 8);
      if (!bits) continue;
      std::memset(m + w, 0, 8);
      for (; bits; bits &= bits - 1) f(w + std::countr_zero(bits) / 8);  // little-endian bytes
    }
  }
  // The 8-bit level of a running sum (clamped to [0, full]).
  std::uint8_t level(std::int32_t value) const;
  // Sums one block of differences from `carry`, writes its 8-bit levels to out, clears it;
  // the running sum at its end.
  std::int32_t convert_block(std::uint32_t* d, std::int32_t carry, std::uint8_t* out) const;

  int width_ = 0, height_ = 0, stride_ = 0, subsamples_ = 1;
  int blocks_ = 0, flags_ = 0;         // per row: blocks of kBlock columns, their flags (8-byte padded)
  bool dirty_ = false;                 // touched since the last to_8bit
  int shift_ = 0;                      // 8-bit level = (value + half) >> shift_, or -1: inv_divisor_
  int full_ = 0;                       // one pixel: 255 · 64 · subsamples
  float inv_divisor_ = 0;              // 8-bit level = value × 255 / full = value × inv_divisor_
  std::vector<std::uint32_t> data_;    // per row: differences of the running coverage
  std::vector<std::uint8_t> touched_;  // per row and block: written since the last to_8bit
};

}  // namespace dgkit::rasterize
