// dgkit::rasterize::Coverage — exact horizontal coverage on sub-scanlines against an independent
// reference, seams, saturation and order independence (rasterize/coverage.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dgkit/rasterize/coverage.hpp"
#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {
namespace {

// The sampling model computed independently: sub-scanline y = v + (k + ½)/S cut by the convex
// polygon's half-planes (no edge walk), its interval's overlap with each pixel, in double.
std::vector<double> reference(const std::vector<Vec2>& poly, int w, int h, int s) {
  std::vector<double> cov(static_cast<std::size_t>(w) * h, 0.0);
  double area2 = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 p = poly[i], q = poly[(i + 1) % poly.size()];
    area2 += p.x * q.y - q.x * p.y;
  }
  const double orient = area2 > 0 ? 1.0 : -1.0;
  for (int v = 0; v < h; ++v)
    for (int k = 0; k < s; ++k) {
      const double y = v + (k + 0.5) / s;
      double lo = -1e300, hi = 1e300;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 p = poly[i], q = poly[(i + 1) % poly.size()];
        // inside: orient * cross(q - p, X - p) >= 0, linear in x on this line: a x + b >= 0
        const double a = -orient * (q.y - p.y), b = orient * ((q.x - p.x) * (y - p.y) + (q.y - p.y) * p.x);
        if (a > 0)
          lo = std::max(lo, -b / a);
        else if (a < 0)
          hi = std::min(hi, -b / a);
        else if (b < 0)
          hi = lo - 1;  // parallel and outside
      }
      for (int u = 0; u < w; ++u) {
        const double o = std::min(hi, u + 1.0) - std::max(lo, static_cast<double>(u));
        if (o > 0) cov[static_cast<std::size_t>(v) * w + u] += o / s;
      }
    }
  return cov;
}

std::vector<std::uint8_t> draw(const std::vector<std::vector<Vec2>>& polys, int w, int h, int s) {
  Coverage c;
  c.reset(w, h, s);
  for (const auto& p : polys) {
    if (p.size() == 3)
      c.fill_triangle(p[0], p[1], p[2]);
    else
      c.fill_convex(p.data(), static_cast<int>(p.size()));
  }
  std::vector<std::uint8_t> plane(static_cast<std::size_t>(w) * h, 7);
  c.to_8bit(plane.data());
  return plane;
}

TEST(RasterCoverage, ConvexPolygonsMatchAnIndependentReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-8.0, 40.0), rad(0.3, 14.0), ang(0.0, 2 * M_PI);
  const int w = 32, h = 24;
  for (const int s : {1, 3, 4, 7, 16})
    for (int trial = 0; trial < 60; ++trial) {
      const int n = 3 + trial % 6;
      const Vec2 c{pos(rng), pos(rng) * 0.6};
      std::vector<double> angles(static_cast<std::size_t>(n));
      for (auto& a : angles) a = ang(rng);
      std::sort(angles.begin(), angles.end());
      const double r = rad(rng);
      std::vector<Vec2> poly;
      for (const double a : angles) poly.push_back({c.x + r * std::cos(a), c.y + 0.7 * r * std::sin(a)});
      const auto got = draw({poly}, w, h, s);
      const auto want = reference(poly, w, h, s);
      for (std::size_t i = 0; i < got.size(); ++i)
        ASSERT_LE(std::abs(got[i] - 255.0 * std::min(want[i], 1.0)), 0.5 + 0.02)
            << "S " << s << " trial " << trial << " pixel " << i % w << "," << i / w << " reference "
            << 255.0 * want[i];
    }
}

TEST(RasterCoverage, TrianglesSharingEdgesSumWithoutSeams) {
  // A 20 x 12 px rectangle cut into a fan of triangles around an interior point.
  const Vec2 ctr{13.37, 9.21};
  const std::vector<Vec2> box{{3.3, 2.6}, {23.3, 2.6}, {23.3, 14.6}, {3.3, 14.6}};
  std::vector<std::vector<Vec2>> fan;
  for (int i = 0; i < 4; ++i) fan.push_back({ctr, box[i], box[(i + 1) % 4]});
  const auto got = draw(fan, 30, 20, 4);
  const auto want = reference(box, 30, 20, 4);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_LE(std::abs(got[i] - 255.0 * want[i]), 0.52) << i;
  EXPECT_EQ(got[10 * 30 + 13], 255);  // the fan's centre
}

TEST(RasterCoverage, OverlapsSaturateAndOrderDoesNotMatter) {
  std::vector<std::vector<Vec2>> many;
  for (int i = 0; i < 2000; ++i) many.push_back({{2.25, 1.5}, {9.75, 1.5}, {9.75, 6.5}, {2.25, 6.5}});
  many.push_back({{0.5, 0.2}, {7.9, 3.3}, {1.0, 7.7}});
  const auto a = draw(many, 12, 8, 4);
  EXPECT_EQ(a[3 * 12 + 5], 255);
  EXPECT_EQ(a[7 * 12 + 11], 0);
  std::reverse(many.begin(), many.end());
  EXPECT_EQ(draw(many, 12, 8, 4), a);
}

// A jittered grid of triangles (two per cell, some cells left out: holes and islands) in
// "world" coordinates, y up; the layer sees them through a flip y -> 30 - y, as crops do.
std::vector<Triangle> jittered_grid(std::mt19937& rng, double x0, double y0, int nx, int ny, double cell) {
  std::uniform_real_distribution<double> jitter(-0.3 * cell, 0.3 * cell);
  std::bernoulli_distribution keep(0.8);
  std::vector<Vec2> pts;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) pts.push_back({x0 + i * cell + jitter(rng), y0 + j * cell + jitter(rng)});
  const auto at = [&](int i, int j) { return pts[static_cast<std::size_t>(j * (nx + 1) + i)]; };
  std::vector<Triangle> tris;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (!keep(rng)) continue;
      tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return tris;
}

Vec2 flip(Vec2 p) { return {p.x, 30.0 - p.y}; }

// The layer drawn from the triangles (fill_triangle) and from their outline.
std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>> both_ways(const std::vector<Triangle>& tris, int w,
                                                                          int h, int s) {
  Coverage a, b;
  a.reset(w, h, s);
  b.reset(w, h, s);
  for (const auto& t : tris) {
    const Vec2 p = flip(t.a), q = flip(t.b), r = flip(t.c);
    a.fill_triangle(p, q, r);
    if (std::min({p.x, q.x, r.x}) <= 0.0 && std::max({p.x, q.x, r.x}) > 0.0) b.add_left_border(p, q, r);
  }
  for (const auto& e : triangle_outline(tris)) b.add_outline_edge(flip(e.a), flip(e.b));
  std::vector<std::uint8_t> pa(static_cast<std::size_t>(w) * h, 7), pb(pa.size(), 9);
  a.to_8bit(pa.data());
  b.to_8bit(pb.data());
  return {pa, pb};
}

TEST(RasterCoverage, OutlineOfDisjointTrianglesIsTheirCoverage) {
  std::mt19937 rng(11);
  for (const int s : {1, 3, 4, 16})
    for (int trial = 0; trial < 8; ++trial) {
      // Grids reaching past every side of a 40 x 30 layer, finer and coarser than a pixel.
      const double cell = trial % 2 ? 0.7 : 3.9;
      const int n = static_cast<int>(60.0 / cell);
      const auto tris = jittered_grid(rng, -9.7 + trial, -11.3 + trial, n, n, cell);
      const auto outline = triangle_outline(tris);
      ASSERT_LT(outline.size(), 3 * tris.size());  // the shared edges cancel
      const auto [want, got] = both_ways(tris, 40, 30, s);
      int differ = 0, worst = 0;
      for (std::size_t i = 0; i < want.size(); ++i) {
        const int d = std::abs(want[i] - got[i]);
        differ += d > 0;
        worst = std::max(worst, d);
      }
      EXPECT_LE(worst, 1) << "S " << s << " trial " << trial;
      EXPECT_LE(differ, 2) << "S " << s << " trial " << trial;  // of 1 200 pixels
    }
}

TEST(RasterCoverage, OutlineAroundTheLayerCoversItAll) {
  // A surface larger than the layer: no outline edge inside, its left side fully covered.
  const std::vector<Triangle> tris{{{-5, -5}, {50, -5}, {50, 40}}, {{-5, -5}, {50, 40}, {-5, 40}}};
  const auto [want, got] = both_ways(tris, 40, 30, 4);
  EXPECT_EQ(got, std::vector<std::uint8_t>(got.size(), 255));
  EXPECT_EQ(got, want);
  // A sliver: never below zero (no wrapped sums turning into full pixels).
  const std::vector<Triangle> sliver{{{3.1, 4.0}, {30.0, 4.0 + 1e-9}, {3.1, 4.0 + 2e-9}}};
  const auto [w2, g2] = both_ways(sliver, 40, 30, 4);
  EXPECT_EQ(*std::max_element(g2.begin(), g2.end()), 0);
}

}  // namespace
}  // namespace dgkit::rasterize
