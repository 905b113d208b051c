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
  if (!(route_width_m > 0.0) || route_width_m > 100.0)
    return bad("route_width", route_width_m, "must be in (0, 100] m");
  if (!(edge_width_px >= 0.0) || edge_width_px > 50.0) return bad("edge_width", edge_width_px, "must be in [0, 50] px");
  if (subsamples < 1 || subsamples > 16) return bad("subsamples", subsamples, "must be 1..16");
  return {};
}

Rasterizer::Rasterizer(const Scene& scene, const CropOptions& opts) : scene_(scene), opts_(opts) {
  throw_if_invalid(opts.check());
}

Vec2 Rasterizer::to_pixel(const Pose2& ego, Vec2 p) const {
  const double c = std::cos(ego.yaw), s = std::sin(ego.yaw);
  const double dx = p.x - ego.x, dy = p.y - ego.y;
  const double x = c * dx + s * dy, y = -s * dx + c * dy;
  return {opts_.ego_u * opts_.width + x / opts_.resolution, opts_.ego_v * opts_.height - y / opts_.resolution};
}

Rasterizer::ToPixel Rasterizer::to_pixel_of(const Pose2& ego) const {
  return {std::cos(ego.yaw),          std::sin(ego.yaw),     ego.x, ego.y, opts_.ego_u * opts_.width,
          opts_.ego_v * opts_.height, 1.0 / opts_.resolution};
}

namespace {

// The frame point at crop pixel (u, v): to_pixel's inverse.
Vec2 frame_point(const CropOptions& o, const Pose2& ego, double u, double v) {
  const double x = (u - o.ego_u * o.width) * o.resolution;    // ego frame, forward
  const double y = -(v - o.ego_v * o.height) * o.resolution;  // ego frame, left
  const double c = std::cos(ego.yaw), s = std::sin(ego.yaw);
  return {ego.x + c * x - s * y, ego.y + s * x + c * y};
}

}  // namespace

std::pair<Vec2, double> Rasterizer::window_disc(const Pose2& ego) const {
  const double r = opts_.resolution;
  const double radius = 0.5 * std::hypot(opts_.width, opts_.height) * r + opts_.edge_width_px * r + r;
  return {frame_point(opts_, ego, 0.5 * opts_.width, 0.5 * opts_.height), radius};
}

std::pair<Vec2, double> Rasterizer::left_side_disc(const Pose2& ego) const {
  const double r = opts_.resolution;
  return {frame_point(opts_, ego, 0.0, 0.5 * opts_.height), 0.5 * opts_.height * r + r};
}

void Rasterizer::render(const Pose2& ego, std::span<const Vec2> route, CropImage& out) {
  const int W = opts_.width, H = opts_.height, S = opts_.subsamples;
  const auto [centre, radius] = window_disc(ego);
  const auto [side_centre, side_radius] = left_side_disc(ego);
  scene_.query(centre, radius, side_centre, side_radius, cand_);
  road_.reset(W, H, S);
  edges_.reset(W, H, S);
  route_.reset(W, H, S);
  const ToPixel px = to_pixel_of(ego);
  // The road from its outline (coverage.hpp): each crossing once, plus what the triangles over
  // the window's left side (all within the side's disc) add there.
  for (const Triangle* tr : cand_.triangles) {
    const Vec2 a = px(tr->a), b = px(tr->b), c = px(tr->c);
    if (std::min({a.x, b.x, c.x}) <= 0.0 && std::max({a.x, b.x, c.x}) > 0.0) road_.add_left_border(a, b, c);
  }
  // Each outline edge once: its crossings for the road, its kerb line for the edge layer.
  const bool kerbs = opts_.edge_width_px > 0.0;
  for (const OutlineEdge* e : cand_.outline) {
    const Vec2 a = px(e->a), b = px(e->b);
    road_.add_outline_edge(a, b);
    if (kerbs && e->kerb) edges_.line(a, b, opts_.edge_width_px);
  }
  if (route.size() >= 2) {
    std::vector<Vec2>& line = route_px_;
    line.clear();
    for (const Vec2& p : route) line.push_back(px(p));
    SurfaceOptions so;
    so.disc_sides = 8;
    for_each_buffer_polygon(line, 0.5 * opts_.route_width_m / opts_.resolution, so, [this](const Vec2* p, int n) {
      if (n == 4)
        route_.fill_rectangle(p);  // a segment's
      else
        route_.fill_convex(p, n);  // a joint's octagon
    });
  }
  out.width = W;
  out.height = H;
  out.pixels.resize(static_cast<std::size_t>(W) * H * 3);
  // 8-bit planes (only the rows and columns drawn are converted, the layers left empty),
  // interleaved as RGB by OpenCV's SIMD merge.
  Coverage* layers[3] = {&road_, &edges_, &route_};
  const std::size_t n = static_cast<std::size_t>(W) * H;
  planes_.resize(3 * n);
  cv::Mat planes[3];
  for (int ch = 0; ch < 3; ++ch) {
    layers[ch]->to_8bit(planes_.data() + ch * n);
    planes[ch] = cv::Mat(H, W, CV_8U, planes_.data() + ch * n);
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
