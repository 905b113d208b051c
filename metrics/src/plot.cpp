#include "dgkit/metrics/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"

namespace dgkit::metrics::plot {

namespace {

constexpr const char* kFont = "DejaVu Sans";

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

void set(cairo_t* cr, const Rgb& c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// Text anchored at (x, y): ax/ay 0 left/top, 0.5 centre, 1 right/bottom.
void text(cairo_t* cr, const std::string& s, double x, double y, double size, double ax, double ay,
          bool bold = false, double angle = 0.0) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -e.x_bearing - ax * e.width, -e.y_bearing - ay * e.height);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

double text_width(cairo_t* cr, const std::string& s, double size) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

std::vector<std::uint8_t> to_png(cairo_surface_t* s) {
  std::vector<std::uint8_t> out;
  cairo_surface_flush(s);
  if (cairo_surface_write_to_png_stream(s, append_bytes, &out) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cairo: PNG encoding failed");
  return out;
}

Surface new_surface(int w, int h) {
  Surface s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h));
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cairo: cannot create a " + std::to_string(w) + "x" + std::to_string(h) + " surface");
  return s;
}

// A cairo surface holding a copy of a BGR image.
Surface image_surface(const Image& img) {
  Surface s = new_surface(img.width, img.height);
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int v = 0; v < img.height; ++v) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(v) * stride);
    const std::uint8_t* src = img.bgr.data() + static_cast<std::size_t>(v) * img.width * 3;
    for (int u = 0; u < img.width; ++u)
      row[u] = (std::uint32_t{src[3 * u + 2]} << 16) | (std::uint32_t{src[3 * u + 1]} << 8) | src[3 * u];
  }
  cairo_surface_mark_dirty(s.get());
  return s;
}

void range_of(const Chart& c, double& x0, double& x1, double& y0, double& y1) {
  x0 = y0 = INFINITY;
  x1 = y1 = -INFINITY;
  for (const auto& s : c.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
      if (i < s.lo.size() && std::isfinite(s.lo[i])) y0 = std::min(y0, s.lo[i]);
      if (i < s.hi.size() && std::isfinite(s.hi[i])) y1 = std::max(y1, s.hi[i]);
    }
  }
  if (c.bars) {
    x0 = -0.5;
    x1 = static_cast<double>(c.categories.size()) - 0.5;
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (!c.bars) {  // markers at the ends stay inside the frame (a range starting at 0 keeps 0)
    const double pad = 0.02 * (x1 - x0);
    x0 = x0 >= 0 && x0 - pad < 0 ? 0.0 : x0 - pad;
    x1 += pad;
  }
  y1 += 0.03 * (y1 - y0);
  if (c.y_from_zero) y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
}

void draw_chart(cairo_t* cr, const Chart& c, double ox, double oy, double w, double h) {
  const Layout L = layout(c, w, h);
  cairo_save(cr);
  cairo_translate(cr, ox, oy);
  cairo_rectangle(cr, 0, 0, w, h);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill(cr);
  const double fs = 13;
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!c.title.empty()) text(cr, c.title, w / 2, 8, fs + 2, 0.5, 0, true);
  // Grid and ticks.
  cairo_set_line_width(cr, 1);
  const double xstep = L.xticks.size() > 1 ? L.xticks[1] - L.xticks[0] : 1;
  const double ystep = L.yticks.size() > 1 ? L.yticks[1] - L.yticks[0] : 1;
  for (double yt : L.yticks) {
    const double y = std::round(L.py(yt)) + 0.5;
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, L.left, y);
    cairo_line_to(cr, L.right, y);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, L.left - 5, y);
    cairo_line_to(cr, L.left, y);
    cairo_stroke(cr);
    text(cr, tick_label(yt, ystep), L.left - 8, y, fs - 1, 1, 0.5);
  }
  if (c.bars) {
    for (std::size_t i = 0; i < c.categories.size(); ++i) {
      const double x = std::round(L.px(static_cast<double>(i))) + 0.5;
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_move_to(cr, x, L.bottom);
      cairo_line_to(cr, x, L.bottom + 5);
      cairo_stroke(cr);
      text(cr, c.categories[i], x, L.bottom + 8, fs - 1, 0.5, 0);
    }
  } else {
    for (double xt : L.xticks) {
      const double x = std::round(L.px(xt)) + 0.5;
      cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
      cairo_move_to(cr, x, L.top);
      cairo_line_to(cr, x, L.bottom);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_move_to(cr, x, L.bottom);
      cairo_line_to(cr, x, L.bottom + 5);
      cairo_stroke(cr);
      text(cr, tick_label(xt, xstep), x, L.bottom + 8, fs - 1, 0.5, 0);
    }
  }
  // Axes frame.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, std::round(L.left) + 0.5, std::round(L.top) + 0.5, std::round(L.right - L.left),
                  std::round(L.bottom - L.top));
  cairo_stroke(cr);
  text(cr, c.xlabel, (L.left + L.right) / 2, h - 6, fs, 0.5, 1);
  text(cr, c.ylabel, 6, (L.top + L.bottom) / 2, fs, 0.5, 0, false, -M_PI / 2);

  // Data, clipped to the plot area.
  cairo_save(cr);
  cairo_rectangle(cr, L.left, L.top, L.right - L.left, L.bottom - L.top);
  cairo_clip(cr);
  const std::size_t ns = c.series.size();
  const double group_w = 0.8, bar_w = ns > 0 ? group_w / static_cast<double>(ns) : group_w;
  for (std::size_t si = 0; si < ns; ++si) {
    const Series& s = c.series[si];
    const Rgb col = palette(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : si);
    const auto X = [&](std::size_t i) {
      return c.bars ? L.px(s.x[i] - group_w / 2 + bar_w * (static_cast<double>(si) + 0.5)) : L.px(s.x[i]);
    };
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (c.bars) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i])) continue;
        const double half = (L.px(bar_w) - L.px(0)) / 2 * 0.9;
        const double y0 = L.py(std::max(L.ymin, 0.0)), y1 = L.py(s.y[i]);
        set(cr, col);
        cairo_rectangle(cr, X(i) - half, std::min(y0, y1), 2 * half, std::abs(y1 - y0));
        cairo_fill(cr);
      }
    } else if (s.line) {
      set(cr, col);
      cairo_set_line_width(cr, 2.2);
      bool pen = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) {
          pen = false;
          continue;
        }
        if (pen) cairo_line_to(cr, X(i), L.py(s.y[i]));
        else cairo_move_to(cr, X(i), L.py(s.y[i]));
        pen = true;
      }
      cairo_stroke(cr);
    }
    if (!c.bars && s.markers) {
      set(cr, col);
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) continue;
        cairo_arc(cr, X(i), L.py(s.y[i]), 3.5, 0, 2 * M_PI);
        cairo_fill(cr);
      }
    }
    // Error bars with caps (black on bars, the series colour on lines).
    cairo_set_line_width(cr, 1.5);
    if (c.bars) cairo_set_source_rgb(cr, 0, 0, 0);
    else set(cr, col);
    for (std::size_t i = 0; i < n && i < s.lo.size() && i < s.hi.size(); ++i) {
      if (!std::isfinite(s.lo[i]) || !std::isfinite(s.hi[i])) continue;
      const double x = X(i), ylo = L.py(s.lo[i]), yhi = L.py(s.hi[i]);
      cairo_move_to(cr, x, ylo);
      cairo_line_to(cr, x, yhi);
      cairo_move_to(cr, x - 5, ylo);
      cairo_line_to(cr, x + 5, ylo);
      cairo_move_to(cr, x - 5, yhi);
      cairo_line_to(cr, x + 5, yhi);
      cairo_stroke(cr);
    }
  }
  cairo_restore(cr);

  // Legend, right of the plot area (layout() reserved the room).
  if (!c.series.empty()) {
    double lw = 0;
    for (const auto& s : c.series) lw = std::max(lw, text_width(cr, s.label, fs - 1));
    const double row = 18, bw = std::min(lw + 40, w - L.right - 12), bh = row * static_cast<double>(ns) + 8;
    const double bx = L.right + 8, by = L.top;
    cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
    cairo_rectangle(cr, bx, by, bw, bh);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 1);
    cairo_stroke(cr);
    for (std::size_t si = 0; si < ns; ++si) {
      const Series& s = c.series[si];
      const double y = by + 4 + row * (static_cast<double>(si) + 0.5);
      set(cr, palette(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : si));
      if (c.bars) {
        cairo_rectangle(cr, bx + 8, y - 5, 20, 10);
        cairo_fill(cr);
      } else {
        cairo_set_line_width(cr, 2.2);
        cairo_move_to(cr, bx + 6, y);
        cairo_line_to(cr, bx + 28, y);
        cairo_stroke(cr);
      }
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(cr, s.label, bx + 34, y, fs - 1, 0, 0.5);
    }
  }
  cairo_restore(cr);
}

void draw_image_panel(cairo_t* cr, const Image& img, const std::string& caption, double ox, double oy,
                      double w, double h, double& scale, double& dx, double& dy) {
  cairo_save(cr);
  cairo_rectangle(cr, ox, oy, w, h);
  cairo_set_source_rgb(cr, 0.95, 0.95, 0.95);
  cairo_fill(cr);
  scale = 1, dx = ox, dy = oy;
  if (img.empty()) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    text(cr, caption, ox + w / 2, oy + h / 2, 14, 0.5, 0.5);
    cairo_restore(cr);
    return;
  }
  const double top = 26;
  scale = std::min(w / img.width, (h - top) / img.height);
  dx = ox + (w - img.width * scale) / 2;
  dy = oy + top + (h - top - img.height * scale) / 2;
  Surface s = image_surface(img);
  cairo_translate(cr, dx, dy);
  cairo_scale(cr, scale, scale);
  cairo_rectangle(cr, 0, 0, img.width, img.height);  // no filter bleed past the image
  cairo_clip(cr);
  cairo_set_source_surface(cr, s.get(), 0, 0);
  // Large magnifications show the pixels (a 4x2 placeholder stays 8 blocks, not a blur).
  cairo_pattern_set_filter(cairo_get_source(cr), scale > 3 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, caption, ox + w / 2, oy + 6, 13, 0.5, 0, true);
}

}  // namespace

Rgb palette(std::size_t i) {
  static const Rgb kColours[] = {{0.000, 0.447, 0.698}, {0.835, 0.369, 0.000}, {0.000, 0.620, 0.451},
                                 {0.800, 0.475, 0.655}, {0.337, 0.706, 0.914}, {0.902, 0.624, 0.000},
                                 {0.941, 0.894, 0.259}, {0.0, 0.0, 0.0}};
  return kColours[i % std::size(kColours)];
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || target < 1) return {};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::floor(lo / step + 1e-9) * step;
  const double last = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> t;
  for (double k = 0;; ++k) {
    double v = first + k * step;
    if (std::abs(v) < step * 1e-9) v = 0;
    t.push_back(v);
    if (v >= last - step * 1e-9) break;
  }
  return t;
}

std::string tick_label(double v, double step) {
  int digits = 0;
  if (step > 0 && step < 1) digits = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (step > 0 && std::abs(step * std::pow(10.0, digits) - std::round(step * std::pow(10.0, digits))) > 1e-6)
    ++digits;  // steps like 0.25
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

Layout layout(const Chart& c, double w, double h) {
  Layout L;
  double x0, x1, y0, y1;
  range_of(c, x0, x1, y0, y1);
  L.yticks = nice_ticks(y0, y1);
  L.xticks = c.bars ? std::vector<double>{} : nice_ticks(x0, x1);
  L.ymin = L.yticks.front();
  L.ymax = L.yticks.back();
  L.xmin = c.bars ? x0 : L.xticks.front();
  L.xmax = c.bars ? x1 : L.xticks.back();
  L.left = 70;
  std::size_t longest = 0;
  for (const auto& s : c.series) longest = std::max(longest, s.label.size());
  // Room for the legend: about 7.5 px per character at its 12 px font, plus the swatch.
  const double legend = c.series.empty() ? 0 : std::min(w / 3, 7.5 * static_cast<double>(longest) + 52);
  L.right = w - 20 - legend;
  L.top = c.title.empty() ? 16 : 36;
  L.bottom = h - 50;
  if (c.equal_aspect) {
    // Widen the range of the axis with fewer pixels per metre so both scales match.
    const double sx = (L.right - L.left) / (L.xmax - L.xmin), sy = (L.bottom - L.top) / (L.ymax - L.ymin);
    if (sx > sy) {
      const double span = (L.right - L.left) / sy, mid = (L.xmin + L.xmax) / 2;
      L.xmin = mid - span / 2;
      L.xmax = mid + span / 2;
      L.xticks.clear();
      for (double t : nice_ticks(L.xmin, L.xmax))
        if (t >= L.xmin - 1e-9 && t <= L.xmax + 1e-9) L.xticks.push_back(t);
    } else {
      const double span = (L.bottom - L.top) / sx, mid = (L.ymin + L.ymax) / 2;
      L.ymin = mid - span / 2;
      L.ymax = mid + span / 2;
      L.yticks.clear();
      for (double t : nice_ticks(L.ymin, L.ymax))
        if (t >= L.ymin - 1e-9 && t <= L.ymax + 1e-9) L.yticks.push_back(t);
    }
  }
  return L;
}

std::vector<std::uint8_t> render_chart(const Chart& c) { return render_charts({c}); }

std::vector<std::uint8_t> render_charts(const std::vector<Chart>& charts) {
  int width = 0, height = 0;
  for (const Chart& c : charts) {
    if (c.width < 200 || c.height < 150 || c.width > 8000 || c.height > 8000)
      throw UsageError("plot: size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                       " outside 200x150 .. 8000x8000 px");
    width = std::max(width, c.width);
    height += c.height;
  }
  if (charts.empty() || height > 8000) throw UsageError("plot: 1 to 8000 px of charts, got " + std::to_string(height));
  Surface s = new_surface(width, height);
  Context cr(cairo_create(s.get()));
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  double y = 0;
  for (const Chart& c : charts) {
    draw_chart(cr.get(), c, 0, y, c.width, c.height);
    y += c.height;
  }
  return to_png(s.get());
}

std::vector<std::uint8_t> render_overlay(const Overlay& o) {
  const double ph = o.panel_height;
  const double cam_w = o.camera.empty() ? ph * 4 / 3 : ph * o.camera.width / o.camera.height;
  const double crop_w = o.crop.empty() ? 0 : ph * o.crop.width / o.crop.height;
  const double chart_w = ph * 1.6;
  const double title_h = o.title.empty() ? 0 : 30;
  const int W = static_cast<int>(std::ceil(cam_w + crop_w + chart_w + 10 * (o.crop.empty() ? 1 : 2)));
  const int H = static_cast<int>(std::ceil(ph + title_h + 26));
  Surface s = new_surface(W, H);
  Context ctx(cairo_create(s.get()));
  cairo_t* cr = ctx.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (!o.title.empty()) text(cr, o.title, W / 2.0, 6, 15, 0.5, 0, true);
  double scale, dx, dy;
  draw_image_panel(cr, o.camera, o.camera.empty() ? "no camera image" : "camera", 0, title_h, cam_w, ph + 26,
                   scale, dx, dy);
  double x = cam_w + 10;
  if (!o.crop.empty()) {
    draw_image_panel(cr, o.crop, "route map (ego frame)", x, title_h, crop_w, ph + 26, scale, dx, dy);
    cairo_save(cr);
    cairo_rectangle(cr, dx, dy, o.crop.width * scale, o.crop.height * scale);
    cairo_clip(cr);
    for (const auto& t : o.trajectories) {
      set(cr, palette(static_cast<std::size_t>(t.colour)));
      cairo_set_line_width(cr, 2.5);
      if (t.dashed) {
        const double d[] = {6, 4};
        cairo_set_dash(cr, d, 2, 0);
      }
      for (std::size_t i = 0; i <= t.x.size(); ++i) {
        double u, v;
        // From the ego origin through every point.
        crop_pixel(o.geometry, o.crop.width, o.crop.height, i == 0 ? 0 : t.x[i - 1], i == 0 ? 0 : t.y[i - 1], u, v);
        if (i == 0) cairo_move_to(cr, dx + u * scale, dy + v * scale);
        else cairo_line_to(cr, dx + u * scale, dy + v * scale);
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    double u, v;
    crop_pixel(o.geometry, o.crop.width, o.crop.height, 0, 0, u, v);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_arc(cr, dx + u * scale, dy + v * scale, 4, 0, 2 * M_PI);
    cairo_fill(cr);
    cairo_restore(cr);
    x += crop_w + 10;
  }
  Chart c;
  c.title = "top-down, ego frame";
  c.xlabel = "x forward [m]";
  c.ylabel = "y left [m]";
  c.equal_aspect = true;
  c.y_from_zero = false;
  for (const auto& t : o.trajectories) {
    Series sr{t.label, {0.0}, {0.0}, {}, {}, true, true, t.colour};
    sr.x.insert(sr.x.end(), t.x.begin(), t.x.end());
    sr.y.insert(sr.y.end(), t.y.begin(), t.y.end());
    c.series.push_back(std::move(sr));
  }
  draw_chart(cr, c, x, title_h, chart_w, ph + 26);
  return to_png(s.get());
}

namespace {
struct Reader {
  const std::vector<std::uint8_t>* data;
  std::size_t pos = 0;
};
cairo_status_t read_bytes(void* closure, unsigned char* out, unsigned int length) {
  auto* r = static_cast<Reader*>(closure);
  if (r->pos + length > r->data->size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(out, r->data->data() + r->pos, length);
  r->pos += length;
  return CAIRO_STATUS_SUCCESS;
}
}  // namespace

Image decode_png(const std::vector<std::uint8_t>& png) {
  Reader r{&png};
  Surface s(cairo_image_surface_create_from_png_stream(read_bytes, &r));
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS) throw DataError("decode_png: not a PNG");
  cairo_surface_flush(s.get());
  Image img;
  img.width = cairo_image_surface_get_width(s.get());
  img.height = cairo_image_surface_get_height(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  img.bgr.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (int v = 0; v < img.height; ++v) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(v) * stride);
    for (int u = 0; u < img.width; ++u) {
      std::uint8_t* d = img.bgr.data() + (static_cast<std::size_t>(v) * img.width + u) * 3;
      d[0] = static_cast<std::uint8_t>(row[u] & 0xff);
      d[1] = static_cast<std::uint8_t>((row[u] >> 8) & 0xff);
      d[2] = static_cast<std::uint8_t>((row[u] >> 16) & 0xff);
    }
  }
  return img;
}

void write_png(const std::filesystem::path& path, const std::vector<std::uint8_t>& png) {
  write_file_atomic(path, std::span<const std::uint8_t>(png.data(), png.size()));
}

}  // namespace dgkit::metrics::plot
