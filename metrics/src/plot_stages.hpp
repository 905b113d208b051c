#pragma once
// The stages of the charts and the overlay with logic of their own (plot.cpp, plot_chart.cpp,
// plot_overlay.cpp), exposed to the unit tests; no cairo here.
#include <cstddef>
#include <vector>

#include "dgkit/metrics/plot.hpp"

namespace dgkit::metrics::plot::detail {

// The data range of a chart before ticks: x0..x1, y0..y1 over the finite points and error bars
// (bars: the categories ±0.5), padded, with 0 when y_from_zero, never empty.
struct Range {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
};
Range range_of(const Chart& c);

// The pixel x of point x of series si (bars: its bar inside the category group).
double series_px(const Chart& c, const Layout& L, std::size_t si, double x);

// The overlay's pixel geometry: panel widths and the image size.
struct OverlaySize {
  double camera_w = 0, crop_w = 0, chart_w = 0, title_h = 0;
  int width = 0, height = 0;
};
OverlaySize overlay_size(const Overlay& o);

// The top-down chart of the trajectories: each from the ego origin, equal aspect.
Chart top_down_chart(const std::vector<Trajectory>& trajectories);

}  // namespace dgkit::metrics::plot::detail
