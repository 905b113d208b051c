// draw_chart(): one chart (axes, grid, ticks, data, error bars, legend) into a cairo rectangle.
#include <algorithm>
#include <cmath>

#include "plot_cairo.hpp"

namespace dgkit::metrics::plot::detail {

namespace {

constexpr double kFontSize = 13;
constexpr double kGroupWidth = 0.8;  // share of a category the bars of a group fill

Rgb series_colour(const Series& s, std::size_t si) {
  return palette(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : si);
}

double bar_width(const Chart& c) {
  const std::size_t ns = c.series.size();
  return ns > 0 ? kGroupWidth / static_cast<double>(ns) : kGroupWidth;
}

void stroke_line(cairo_t* cr, double x0, double y0, double x1, double y1) {
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
}

// White background and the title.
void draw_background(cairo_t* cr, const Chart& c, double w, double h) {
  cairo_rectangle(cr, 0, 0, w, h);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  if (!c.title.empty()) text(cr, c.title, w / 2, 8, kFontSize + 2, 0.5, 0, true);
}

// Horizontal grid lines, y ticks and their labels.
void draw_y_axis(cairo_t* cr, const Layout& L) {
  cairo_set_line_width(cr, 1);
  const double ystep = L.yticks.size() > 1 ? L.yticks[1] - L.yticks[0] : 1;
  for (double yt : L.yticks) {
    const double y = std::round(L.py(yt)) + 0.5;
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    stroke_line(cr, L.left, y, L.right, y);
    cairo_set_source_rgb(cr, 0, 0, 0);
    stroke_line(cr, L.left - 5, y, L.left, y);
    text(cr, tick_label(yt, ystep), L.left - 8, y, kFontSize - 1, 1, 0.5);
  }
}

// Category labels (bars) or vertical grid lines, x ticks and their labels.
void draw_x_axis(cairo_t* cr, const Chart& c, const Layout& L) {
  if (c.bars) {
    for (std::size_t i = 0; i < c.categories.size(); ++i) {
      const double x = std::round(L.px(static_cast<double>(i))) + 0.5;
      cairo_set_source_rgb(cr, 0, 0, 0);
      stroke_line(cr, x, L.bottom, x, L.bottom + 5);
      text(cr, c.categories[i], x, L.bottom + 8, kFontSize - 1, 0.5, 0);
    }
    return;
  }
  const double xstep = L.xticks.size() > 1 ? L.xticks[1] - L.xticks[0] : 1;
  for (double xt : L.xticks) {
    const double x = std::round(L.px(xt)) + 0.5;
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    stroke_line(cr, x, L.top, x, L.bottom);
    cairo_set_source_rgb(cr, 0, 0, 0);
    stroke_line(cr, x, L.bottom, x, L.bottom + 5);
    text(cr, tick_label(xt, xstep), x, L.bottom + 8, kFontSize - 1, 0.5, 0);
  }
}

// The frame around the plot area and the axis labels.
void draw_frame(cairo_t* cr, const Chart& c, const Layout& L, double h) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, std::round(L.left) + 0.5, std::round(L.top) + 0.5, std::round(L.right - L.left),
                  std::round(L.bottom - L.top));
  cairo_stroke(cr);
  text(cr, c.xlabel, (L.left + L.right) / 2, h - 6, kFontSize, 0.5, 1);
  text(cr, c.ylabel, 6, (L.top + L.bottom) / 2, kFontSize, 0.5, 0, false, -M_PI / 2);
}

void draw_bars(cairo_t* cr, const Chart& c, const Layout& L, std::size_t si, const Rgb& col) {
  const Series& s = c.series[si];
  const double half = (L.px(bar_width(c)) - L.px(0)) / 2 * 0.9;
  for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
    if (!std::isfinite(s.y[i])) continue;
    const double y0 = L.py(std::max(L.ymin, 0.0)), y1 = L.py(s.y[i]);
    set(cr, col);
    cairo_rectangle(cr, series_px(c, L, si, s.x[i]) - half, std::min(y0, y1), 2 * half, std::abs(y1 - y0));
    cairo_fill(cr);
  }
}

// The series' line, broken at non-finite points, and its markers.
void draw_line(cairo_t* cr, const Chart& c, const Layout& L, std::size_t si, const Rgb& col) {
  const Series& s = c.series[si];
  const std::size_t n = std::min(s.x.size(), s.y.size());
  const auto finite = [&](std::size_t i) { return std::isfinite(s.y[i]) && std::isfinite(s.x[i]); };
  set(cr, col);
  if (s.line) {
    cairo_set_line_width(cr, 2.2);
    bool pen = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(i)) {
        pen = false;
        continue;
      }
      if (pen)
        cairo_line_to(cr, series_px(c, L, si, s.x[i]), L.py(s.y[i]));
      else
        cairo_move_to(cr, series_px(c, L, si, s.x[i]), L.py(s.y[i]));
      pen = true;
    }
    cairo_stroke(cr);
  }
  if (!s.markers) return;
  set(cr, col);
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(i)) continue;
    cairo_arc(cr, series_px(c, L, si, s.x[i]), L.py(s.y[i]), 3.5, 0, 2 * M_PI);
    cairo_fill(cr);
  }
}

// Error bars with caps (black on bars, the series colour on lines).
void draw_error_bars(cairo_t* cr, const Chart& c, const Layout& L, std::size_t si, const Rgb& col) {
  const Series& s = c.series[si];
  cairo_set_line_width(cr, 1.5);
  if (c.bars)
    cairo_set_source_rgb(cr, 0, 0, 0);
  else
    set(cr, col);
  const std::size_t n = std::min(s.x.size(), s.y.size());
  for (std::size_t i = 0; i < n && i < s.lo.size() && i < s.hi.size(); ++i) {
    if (!std::isfinite(s.lo[i]) || !std::isfinite(s.hi[i])) continue;
    const double x = series_px(c, L, si, s.x[i]), ylo = L.py(s.lo[i]), yhi = L.py(s.hi[i]);
    cairo_move_to(cr, x, ylo);
    cairo_line_to(cr, x, yhi);
    cairo_move_to(cr, x - 5, ylo);
    cairo_line_to(cr, x + 5, ylo);
    cairo_move_to(cr, x - 5, yhi);
    cairo_line_to(cr, x + 5, yhi);
    cairo_stroke(cr);
  }
}

// The horizontal reference lines: dark grey, dashed.
void draw_hlines(cairo_t* cr, const Chart& c, const Layout& L) {
  const double dash[] = {6.0, 4.0};
  cairo_save(cr);
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_set_line_width(cr, 1.5);
  cairo_set_dash(cr, dash, 2, 0);
  for (double h : c.hlines) {
    if (!std::isfinite(h)) continue;
    const double y = std::round(L.py(h)) + 0.5;
    stroke_line(cr, L.left, y, L.right, y);
  }
  cairo_restore(cr);
}

// Every series, clipped to the plot area, and the reference lines over them.
void draw_data(cairo_t* cr, const Chart& c, const Layout& L) {
  cairo_save(cr);
  cairo_rectangle(cr, L.left, L.top, L.right - L.left, L.bottom - L.top);
  cairo_clip(cr);
  for (std::size_t si = 0; si < c.series.size(); ++si) {
    const Rgb col = series_colour(c.series[si], si);
    if (c.bars)
      draw_bars(cr, c, L, si, col);
    else
      draw_line(cr, c, L, si, col);
    draw_error_bars(cr, c, L, si, col);
  }
  draw_hlines(cr, c, L);
  cairo_restore(cr);
}

// The legend, right of the plot area (layout() reserved the room).
void draw_legend(cairo_t* cr, const Chart& c, const Layout& L, double w) {
  if (c.series.empty()) return;
  const std::size_t ns = c.series.size();
  double lw = 0;
  for (const auto& s : c.series) lw = std::max(lw, text_width(cr, s.label, kFontSize - 1));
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
    set(cr, series_colour(s, si));
    if (c.bars) {
      cairo_rectangle(cr, bx + 8, y - 5, 20, 10);
      cairo_fill(cr);
    } else {
      cairo_set_line_width(cr, 2.2);
      stroke_line(cr, bx + 6, y, bx + 28, y);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    text(cr, s.label, bx + 34, y, kFontSize - 1, 0, 0.5);
  }
}

}  // namespace

double series_px(const Chart& c, const Layout& L, std::size_t si, double x) {
  if (!c.bars) return L.px(x);
  return L.px(x - kGroupWidth / 2 + bar_width(c) * (static_cast<double>(si) + 0.5));
}

void draw_chart(cairo_t* cr, const Chart& c, double ox, double oy, double w, double h) {
  const Layout L = layout(c, w, h);
  cairo_save(cr);
  cairo_translate(cr, ox, oy);
  draw_background(cr, c, w, h);
  draw_y_axis(cr, L);
  draw_x_axis(cr, c, L);
  draw_frame(cr, c, L, h);
  draw_data(cr, c, L);
  draw_legend(cr, c, L, w);
  cairo_restore(cr);
}

}  // namespace dgkit::metrics::plot::detail
