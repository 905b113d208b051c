#pragma once
// Ego-centred route-map crops: the window around a pose, rotated to its heading, drawn from
// the scene's candidates by an anti-aliased coverage rasteriser (convex polygons, exact
// horizontal coverage on `subsamples` sub-scanlines per row, 16-bit fixed point: coverage.hpp).
//
// Crop coordinates: column u to the right, row v down, pixel (u, v) covers [u, u+1) x [v, v+1).
// The ego frame (x forward, y left) maps to u = ego_u * width + x / resolution,
// v = ego_v * height - y / resolution: the heading points right, left is up.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dgkit/rasterize/coverage.hpp"
#include "dgkit/rasterize/scene.hpp"

namespace dgkit::rasterize {

// The road map's types, as the drawing uses them (dgkit/map).
using map::Pose2;
using map::Vec2;

struct CropOptions {
  int width = 400;             // px
  int height = 200;            // px
  double resolution = 0.5;     // m per pixel
  double ego_u = 0.25;         // ego position, fraction of the width from the left
  double ego_v = 0.5;          // ego position, fraction of the height from the top
  double route_width_m = 3.0;  // the route is buffered to this width
  double edge_width_px = 1.5;  // width of the road-edge lines
  int subsamples = 4;          // sub-scanlines per row (vertical anti-aliasing levels)
  // Empty when valid, else a message naming the field, its value and the rule.
  std::string check() const;
};

// Three channels, row-major, interleaved: 0 drivable road, 1 road edges, 2 route.
// PNG files store them as R, G, B.
struct CropImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t at(int u, int v, int channel) const {
    return pixels[(static_cast<std::size_t>(v) * width + u) * 3 + channel];
  }
};

// Not thread-safe: one per thread (it owns its buffers).
class Rasterizer {
 public:
  Rasterizer(const Scene& scene, const CropOptions& opts);
  const CropOptions& options() const { return opts_; }

  // Renders the crop at ego; route is a polyline in frame coordinates (may be empty).
  void render(const Pose2& ego, std::span<const Vec2> route, CropImage& out);

  // Frame point -> crop pixel coordinates for the given ego pose.
  Vec2 to_pixel(const Pose2& ego, Vec2 p) const;
  // The same map with the rotation computed once (render draws hundreds of points).
  struct ToPixel {
    double c, s, ex, ey, u0, v0, inv_res;
    Vec2 operator()(Vec2 p) const {
      const double dx = p.x - ex, dy = p.y - ey;
      return {u0 + (c * dx + s * dy) * inv_res, v0 - (-s * dx + c * dy) * inv_res};
    }
  };
  ToPixel to_pixel_of(const Pose2& ego) const;
  // Centre (frame coordinates) and radius (m) of the disc covering the crop window.
  std::pair<Vec2, double> window_disc(const Pose2& ego) const;
  // Centre and radius of the disc covering the window's left side (u = 0), with a pixel to
  // spare: the triangles the road layer needs (coverage.hpp, add_left_border).
  std::pair<Vec2, double> left_side_disc(const Pose2& ego) const;
  std::size_t last_triangles() const { return cand_.triangles.size(); }
  std::size_t last_outline() const { return cand_.outline.size(); }

 private:
  const Scene& scene_;
  CropOptions opts_;
  Candidates cand_;
  Coverage road_, edges_, route_;
  std::vector<std::uint8_t> planes_;  // the layers at 8 bits, before interleaving
  std::vector<Vec2> route_px_;        // the route in pixels
};

// Lossless PNG (R road, G edges, B route), byte-identical for identical images.
std::vector<std::uint8_t> encode_png(const CropImage& img);

}  // namespace dgkit::rasterize
