#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/rasterize/raster.hpp"

namespace dgkit::rasterize {

std::string CropOptions::check() const {
  const auto bad = [](const std::string& field, double v, const std::string& rule) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return field + " = " + buf + ": " + rule;
  };
  if (width < 8 || width > 8192) return bad("width", width, "must be 8..8192 px");
  if (height < 8 || height > 8192) return bad("height", height, "must be 8..8192 px");
  if (!(resolution > 0.0) || resolution > 100.0) return bad("resolution", resolution, "must be in (0, 100] m/px");
  if (!(ego_u >= 0.0 && ego_u <= 1.0)) return bad("ego_u", ego_u, "must be in [0, 1]");
  if (!(ego_v >= 0.0 && ego_v <= 1.0)) return bad("ego_v", ego_v, "must be in [0, 1]");
  if (!(route_width_m > 0.0) || route_width_m > 100.0) return bad("route_width", route_width_m, "must be in (0, 100] m");
  if (!(edge_width_px >= 0.0) || edge_width_px > 50.0) return bad("edge_width", edge_width_px, "must be in [0, 50] px");
  if (subsamples < 1 || subsamples > 16) return bad("subsamples", subsamples, "must be 1..16");
  return {};
}

void Coverage::reset(int width, int height) {
  width_ = width;
  height_ = height;
  data_.assign(static_cast<std::size_t>(width) * height, 0.0f);
}

void Coverage::fill_convex(const Vec2* pts, int n, int subsamples) {
  double ymin = pts[0].y, ymax = pts[0].y, xmin = pts[0].x, xmax = pts[0].x;
  for (int i = 1; i < n; ++i) {
    ymin = std::min(ymin, pts[i].y);
    ymax = std::max(ymax, pts[i].y);
    xmin = std::min(xmin, pts[i].x);
    xmax = std::max(xmax, pts[i].x);
  }
  if (ymax <= 0.0 || ymin >= height_ || xmax <= 0.0 || xmin >= width_) return;
  const double s = subsamples;
  const float w = static_cast<float>(1.0 / s);
  // Sub-scanline k samples y = (k + 0.5) / s; the first with y >= ymin.
  const long k0 = std::max(0L, static_cast<long>(std::ceil(ymin * s - 0.5)));
  const long k1 = std::min(static_cast<long>(height_) * subsamples - 1,
                           static_cast<long>(std::ceil(ymax * s - 0.5)) - 1);
  // Edges in canonical order (lower end first), so that an edge shared by two polygons gives
  // bit-identical crossings in both: their coverages then sum exactly, without seams. The
  // slope is divided once per edge, not once per sub-scanline.
  struct ScanEdge {
    double y0, y1, x0, slope;
  };
  ScanEdge edge_buf[16];
  std::vector<ScanEdge> edge_vec;
  ScanEdge* edges = edge_buf;
  if (n > 16) {
    edge_vec.resize(static_cast<std::size_t>(n));
    edges = edge_vec.data();
  }
  int ne = 0;
  for (int i = 0; i < n; ++i) {
    Vec2 p = pts[i], q = pts[(i + 1) % n];
    if (p.y > q.y) std::swap(p, q);
    if (!(p.y < q.y)) continue;  // horizontal: never crossed by a sub-scanline
    edges[ne++] = {p.y, q.y, p.x, (q.x - p.x) / (q.y - p.y)};
  }
  if (k1 < k0) return;
  // Edge by edge over its own sub-scanlines (not every edge for every sub-scanline): the
  // leftmost and rightmost crossing of each sub-scanline, then one span each.
  const std::size_t rows = static_cast<std::size_t>(k1 - k0 + 1);
  double bounds_buf[2 * 256];
  std::vector<double> bounds_vec;
  double* xl = bounds_buf;
  if (rows > 256) {
    bounds_vec.resize(2 * rows);
    xl = bounds_vec.data();
  }
  double* xr = xl + rows;
  std::fill(xl, xl + rows, 1e300);
  std::fill(xr, xr + rows, -1e300);
  for (int i = 0; i < ne; ++i) {
    const ScanEdge& e = edges[i];
    // Sub-scanlines with e.y0 <= y < e.y1, y = (k + 0.5) / s.
    // One more at each end: the exact test below decides (y as computed here).
    const long ka = std::max(k0, static_cast<long>(std::ceil(e.y0 * s - 0.5)) - 1);
    const long kb = std::min(k1, static_cast<long>(std::ceil(e.y1 * s - 0.5)));
    for (long k = ka; k <= kb; ++k) {
      const double y = (static_cast<double>(k) + 0.5) / s;
      if (!(e.y0 <= y && y < e.y1)) continue;
      const double x = e.x0 + (y - e.y0) * e.slope;
      const std::size_t r = static_cast<std::size_t>(k - k0);
      xl[r] = std::min(xl[r], x);
      xr[r] = std::max(xr[r], x);
    }
  }
  for (long k = k0; k <= k1; ++k) {
    const std::size_t r = static_cast<std::size_t>(k - k0);
    span(k, subsamples, xl[r], xr[r], w);
  }
}

inline void Coverage::span(long k, int subsamples, double xl, double xr, float w) {
  xl = std::max(xl, 0.0);
  xr = std::min(xr, static_cast<double>(width_));
  if (!(xl < xr)) return;
  float* row = data_.data() + static_cast<std::size_t>(k / subsamples) * width_;
  const int i0 = static_cast<int>(xl), i1 = static_cast<int>(xr);
  if (i0 == i1) {
    row[i0] += static_cast<float>(xr - xl) * w;
    return;
  }
  row[i0] += static_cast<float>(i0 + 1 - xl) * w;
  for (int i = i0 + 1; i < i1; ++i) row[i] += w;
  if (i1 < width_) row[i1] += static_cast<float>(xr - i1) * w;
}

void Coverage::fill_triangle(Vec2 a, Vec2 b, Vec2 c, int subsamples) {
  if (a.y > b.y) std::swap(a, b);
  if (b.y > c.y) std::swap(b, c);
  if (a.y > b.y) std::swap(a, b);
  const double xmin = std::min({a.x, b.x, c.x}), xmax = std::max({a.x, b.x, c.x});
  if (c.y <= 0.0 || a.y >= height_ || xmax <= 0.0 || xmin >= width_ || !(a.y < c.y)) return;
  const double s = subsamples;
  const float w = static_cast<float>(1.0 / s);
  const long k0 = std::max(0L, static_cast<long>(std::ceil(a.y * s - 0.5)));
  const long k1 = std::min(static_cast<long>(height_) * subsamples - 1, static_cast<long>(std::ceil(c.y * s - 0.5)) - 1);
  // Lower end first, slope divided once: the crossings fill_convex computes, to the bit.
  const double long_slope = (c.x - a.x) / (c.y - a.y);
  const double ab_slope = a.y < b.y ? (b.x - a.x) / (b.y - a.y) : 0.0;
  const double bc_slope = b.y < c.y ? (c.x - b.x) / (c.y - b.y) : 0.0;
  for (long k = k0; k <= k1; ++k) {
    const double y = (static_cast<double>(k) + 0.5) / s;
    const double x_long = a.x + (y - a.y) * long_slope;
    const double x_short = y < b.y ? a.x + (y - a.y) * ab_slope : b.x + (y - b.y) * bc_slope;
    span(k, subsamples, std::min(x_long, x_short), std::max(x_long, x_short), w);
  }
}

void Coverage::line(Vec2 a, Vec2 b, double width_px, int subsamples) {
  const double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
  if (l < 1e-9) return;
  const double nx = -dy / l * 0.5 * width_px, ny = dx / l * 0.5 * width_px;
  const Vec2 q[4] = {{a.x - nx, a.y - ny}, {b.x - nx, b.y - ny}, {b.x + nx, b.y + ny}, {a.x + nx, a.y + ny}};
  fill_convex(q, 4, subsamples);
}

Rasterizer::Rasterizer(const Scene& scene, const CropOptions& opts) : scene_(scene), opts_(opts) {
  if (std::string e = opts.check(); !e.empty()) throw UsageError("crop options: " + e);
}

Vec2 Rasterizer::to_pixel(const Pose2& ego, Vec2 p) const {
  const double c = std::cos(ego.yaw), s = std::sin(ego.yaw);
  const double dx = p.x - ego.x, dy = p.y - ego.y;
  const double x = c * dx + s * dy, y = -s * dx + c * dy;
  return {opts_.ego_u * opts_.width + x / opts_.resolution, opts_.ego_v * opts_.height - y / opts_.resolution};
}

Rasterizer::ToPixel Rasterizer::to_pixel_of(const Pose2& ego) const {
  return {std::cos(ego.yaw), std::sin(ego.yaw), ego.x, ego.y, opts_.ego_u * opts_.width, opts_.ego_v * opts_.height,
          1.0 / opts_.resolution};
}

std::pair<Vec2, double> Rasterizer::window_disc(const Pose2& ego) const {
  const double r = opts_.resolution;
  const double x = (0.5 - opts_.ego_u) * opts_.width * r;   // ego frame, forward
  const double y = -(0.5 - opts_.ego_v) * opts_.height * r; // ego frame, left
  const double c = std::cos(ego.yaw), s = std::sin(ego.yaw);
  const Vec2 centre{ego.x + c * x - s * y, ego.y + s * x + c * y};
  const double radius = 0.5 * std::hypot(opts_.width, opts_.height) * r + opts_.edge_width_px * r + r;
  return {centre, radius};
}

void Rasterizer::render(const Pose2& ego, std::span<const Vec2> route, CropImage& out) {
  const int W = opts_.width, H = opts_.height, S = opts_.subsamples;
  const auto [centre, radius] = window_disc(ego);
  scene_.query(centre, radius, cand_);
  road_.reset(W, H);
  edges_.reset(W, H);
  route_.reset(W, H);
  const ToPixel px = to_pixel_of(ego);
  for (const Triangle* tr : cand_.triangles) road_.fill_triangle(px(tr->a), px(tr->b), px(tr->c), S);
  if (opts_.edge_width_px > 0.0)
    for (const Segment* sg : cand_.edges) edges_.line(px(sg->a), px(sg->b), opts_.edge_width_px, S);
  if (route.size() >= 2) {
    std::vector<Vec2> line;
    line.reserve(route.size());
    for (const Vec2& p : route) line.push_back(px(p));
    SurfaceOptions so;
    so.disc_sides = 8;
    for (const auto& poly : buffer_polyline(line, 0.5 * opts_.route_width_m / opts_.resolution, so))
      route_.fill_convex(poly.data(), static_cast<int>(poly.size()), S);
  }
  out.width = W;
  out.height = H;
  out.pixels.resize(static_cast<std::size_t>(W) * H * 3);
  // Coverage to 8 bits (x 255, rounded, saturated at full coverage) and the three planes
  // interleaved as RGB: OpenCV's SIMD conversion and merge, half the time of a scalar loop.
  const Coverage* layers[3] = {&road_, &edges_, &route_};
  const std::size_t n = static_cast<std::size_t>(W) * H;
  planes_.resize(3 * n);
  cv::Mat planes[3];
  for (int ch = 0; ch < 3; ++ch) {
    planes[ch] = cv::Mat(H, W, CV_8U, planes_.data() + ch * n);
    cv::Mat(H, W, CV_32F, const_cast<float*>(layers[ch]->data())).convertTo(planes[ch], CV_8U, 255.0);
  }
  cv::Mat rgb(H, W, CV_8UC3, out.pixels.data());
  cv::merge(planes, 3, rgb);
}

std::vector<std::uint8_t> encode_png(const CropImage& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> out;
  // OpenCV's defaults (no parameters): SUB filter, zlib level 1, Z_RLE. Crops are mostly flat:
  // measured 0.61 ms a 400x200 crop and 12.7 KiB, against 1.64 ms and 12.5 KiB for an explicit
  // level 3 (which also switches to the default strategy and adaptive filtering).
  cv::imencode(".png", bgr, out);
  return out;
}

}  // namespace dgkit::rasterize
