#pragma once
// What the plot sources share inside the library (plot.cpp, plot_chart.cpp, plot_overlay.cpp):
// cairo handles, text, PNG encoding, and the chart drawing the overlay reuses. Cairo stays in
// these files.
#include <cairo.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dgkit/metrics/plot.hpp"
#include "plot_stages.hpp"

namespace dgkit::metrics::plot::detail {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

inline void set(cairo_t* cr, const Rgb& c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// Text anchored at (x, y): ax/ay 0 left/top, 0.5 centre, 1 right/bottom.
void text(cairo_t* cr, const std::string& s, double x, double y, double size, double ax, double ay, bool bold = false,
          double angle = 0.0);
double text_width(cairo_t* cr, const std::string& s, double size);

std::vector<std::uint8_t> to_png(cairo_surface_t* s);
Surface new_surface(int w, int h);
// A cairo surface holding a copy of a BGR image.
Surface image_surface(const Image& img);

// Draws c into the rectangle (ox, oy, w, h) of cr.
void draw_chart(cairo_t* cr, const Chart& c, double ox, double oy, double w, double h);

}  // namespace dgkit::metrics::plot::detail
