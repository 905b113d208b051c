// render_overlay(): camera image | route-map crop with the trajectories | top-down chart.
#include <algorithm>
#include <cmath>

#include "plot_cairo.hpp"

namespace dgkit::metrics::plot {

namespace {

constexpr double kPanelGap = 10;     // between panels (px)
constexpr double kCaptionRoom = 26;  // below each panel's images: room for the caption (px)

struct Placement {
  double scale = 1, dx = 0, dy = 0;  // image pixel (u, v) lands at (dx + u·scale, dy + v·scale)
};

// An image scaled to fit (ox, oy, w, h) below a caption, or the caption alone when it is empty.
Placement draw_image_panel(cairo_t* cr, const Image& img, const std::string& caption, double ox, double oy, double w,
                           double h) {
  cairo_save(cr);
  cairo_rectangle(cr, ox, oy, w, h);
  cairo_set_source_rgb(cr, 0.95, 0.95, 0.95);
  cairo_fill(cr);
  Placement p{1, ox, oy};
  if (img.empty()) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    detail::text(cr, caption, ox + w / 2, oy + h / 2, 14, 0.5, 0.5);
    cairo_restore(cr);
    return p;
  }
  const double top = 26;
  p.scale = std::min(w / img.width, (h - top) / img.height);
  p.dx = ox + (w - img.width * p.scale) / 2;
  p.dy = oy + top + (h - top - img.height * p.scale) / 2;
  detail::Surface s = detail::image_surface(img);
  cairo_translate(cr, p.dx, p.dy);
  cairo_scale(cr, p.scale, p.scale);
  cairo_rectangle(cr, 0, 0, img.width, img.height);  // no filter bleed past the image
  cairo_clip(cr);
  cairo_set_source_surface(cr, s.get(), 0, 0);
  // Large magnifications show the pixels (a 4x2 placeholder stays 8 blocks, not a blur).
  cairo_pattern_set_filter(cairo_get_source(cr), p.scale > 3 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  detail::text(cr, caption, ox + w / 2, oy + 6, 13, 0.5, 0, true);
  return p;
}

// One trajectory on the crop, from the ego origin through every point.
void draw_crop_trajectory(cairo_t* cr, const Overlay& o, const Placement& p, const Trajectory& t) {
  detail::set(cr, palette(static_cast<std::size_t>(t.colour)));
  cairo_set_line_width(cr, 2.5);
  if (t.dashed) {
    const double d[] = {6, 4};
    cairo_set_dash(cr, d, 2, 0);
  }
  for (std::size_t i = 0; i <= t.x.size(); ++i) {
    double u, v;
    crop_pixel(o.geometry, o.crop.width, o.crop.height, i == 0 ? 0 : t.x[i - 1], i == 0 ? 0 : t.y[i - 1], u, v);
    if (i == 0)
      cairo_move_to(cr, p.dx + u * p.scale, p.dy + v * p.scale);
    else
      cairo_line_to(cr, p.dx + u * p.scale, p.dy + v * p.scale);
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
}

// The crop panel at x: the crop, every trajectory on it and the ego position (white dot).
void draw_crop_panel(cairo_t* cr, const Overlay& o, const detail::OverlaySize& size, double x) {
  const Placement p = draw_image_panel(cr, o.crop, "route map (ego frame)", x, size.title_h, size.crop_w,
                                       o.panel_height + kCaptionRoom);
  cairo_save(cr);
  cairo_rectangle(cr, p.dx, p.dy, o.crop.width * p.scale, o.crop.height * p.scale);
  cairo_clip(cr);
  for (const auto& t : o.trajectories) draw_crop_trajectory(cr, o, p, t);
  double u, v;
  crop_pixel(o.geometry, o.crop.width, o.crop.height, 0, 0, u, v);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_arc(cr, p.dx + u * p.scale, p.dy + v * p.scale, 4, 0, 2 * M_PI);
  cairo_fill(cr);
  cairo_restore(cr);
}

}  // namespace

namespace detail {

OverlaySize overlay_size(const Overlay& o) {
  OverlaySize s;
  const double ph = o.panel_height;
  s.camera_w = o.camera.empty() ? ph * 4 / 3 : ph * o.camera.width / o.camera.height;
  s.crop_w = o.crop.empty() ? 0 : ph * o.crop.width / o.crop.height;
  s.chart_w = ph * 1.6;
  s.title_h = o.title.empty() ? 0 : 30;
  s.width = static_cast<int>(std::ceil(s.camera_w + s.crop_w + s.chart_w + kPanelGap * (o.crop.empty() ? 1 : 2)));
  s.height = static_cast<int>(std::ceil(ph + s.title_h + kCaptionRoom));
  return s;
}

Chart top_down_chart(const std::vector<Trajectory>& trajectories) {
  Chart c;
  c.title = "top-down, ego frame";
  c.xlabel = "x forward [m]";
  c.ylabel = "y left [m]";
  c.equal_aspect = true;
  c.y_from_zero = false;
  for (const auto& t : trajectories) {
    Series sr{t.label, {0.0}, {0.0}, {}, {}, true, true, t.colour};
    sr.x.insert(sr.x.end(), t.x.begin(), t.x.end());
    sr.y.insert(sr.y.end(), t.y.begin(), t.y.end());
    c.series.push_back(std::move(sr));
  }
  return c;
}

}  // namespace detail

std::vector<std::uint8_t> render_overlay(const Overlay& o) {
  const detail::OverlaySize size = detail::overlay_size(o);
  const double ph = o.panel_height + kCaptionRoom;
  detail::Surface s = detail::new_surface(size.width, size.height);
  detail::Context ctx(cairo_create(s.get()));
  cairo_t* cr = ctx.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (!o.title.empty()) detail::text(cr, o.title, size.width / 2.0, 6, 15, 0.5, 0, true);
  draw_image_panel(cr, o.camera, o.camera.empty() ? "no camera image" : "camera", 0, size.title_h, size.camera_w, ph);
  double x = size.camera_w + kPanelGap;
  if (!o.crop.empty()) {
    draw_crop_panel(cr, o, size, x);
    x += size.crop_w + kPanelGap;
  }
  detail::draw_chart(cr, detail::top_down_chart(o.trajectories), x, size.title_h, size.chart_w, ph);
  return detail::to_png(s.get());
}

}  // namespace dgkit::metrics::plot
