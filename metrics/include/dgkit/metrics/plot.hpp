#pragma once
// Charts drawn with cairo and written as PNG (docs/dgeval.md, "plot"): line charts with error
// bars (error against horizon, distributions), grouped bar charts with error bars (a metric per
// domain), and the per-sample overlay (camera image | route-map crop | top-down axes) with the
// ground-truth and predicted trajectories in the ego frame. Cairo stays inside plot.cpp.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dgkit::metrics::plot {

struct Rgb {
  double r = 0, g = 0, b = 0;  // 0..1
};
// Colour i of the fixed, colour-blind-safe palette (Okabe–Ito), cycling.
Rgb palette(std::size_t i);

// Tick positions for an axis covering [lo, hi]: multiples of a step of 1, 2 or 5 × 10^k chosen
// so that about `target` ticks fall inside; the returned range [front, back] covers [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// A tick label: the value with as many decimals as the step needs ("0.5", "10", "0.25").
std::string tick_label(double v, double step);

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // error bars (empty: none; NaN entries: none at that point)
  bool line = true;            // connect the points
  bool markers = true;         // a dot at each point
  int colour = -1;             // palette index (-1: the series' position)
};

struct Chart {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
  // Bar chart: x of every series is the category index 0..n-1; bars are grouped per category.
  std::vector<std::string> categories;
  bool bars = false;
  bool equal_aspect = false;      // one metre is as long on both axes (top-down views)
  bool y_from_zero = true;        // include 0 in the y range (errors, shares)
  std::vector<double> hlines;     // horizontal reference lines at these y (dashed, inside the y range)
  int width = 900, height = 540;  // pixels
};

// Where data lands in the image: the plot rectangle in pixels and the data range it shows.
struct Layout {
  double left = 0, top = 0, right = 0, bottom = 0;  // plot area, pixels
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;    // data range of the plot area
  std::vector<double> xticks, yticks;
  double px(double x) const { return left + (x - xmin) / (xmax - xmin) * (right - left); }
  double py(double y) const { return bottom - (y - ymin) / (ymax - ymin) * (bottom - top); }
};
// The layout render_chart uses for a chart drawn into a w × h rectangle.
Layout layout(const Chart& c, double w, double h);

// PNG bytes of a chart (c.width × c.height, white background).
std::vector<std::uint8_t> render_chart(const Chart& c);
// PNG bytes of charts one above the other (as wide as the widest, white background).
std::vector<std::uint8_t> render_charts(const std::vector<Chart>& charts);

// An image given as 8-bit BGR rows (OpenCV's layout), empty when absent.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;  // width * height * 3
  bool empty() const { return width == 0 || height == 0; }
};

struct Trajectory {
  std::string label;
  std::vector<double> x, y;  // ego frame, m (x forward, y left)
  int colour = 0;            // palette index
  bool dashed = false;
};

// Route-map crop geometry (docs/dgraster.md): ego frame (x, y) maps to
// u = ego_u·width + x/resolution, v = ego_v·height − y/resolution.
struct CropGeometry {
  double resolution_m_per_px = 0.5;
  double ego_u = 0.25, ego_v = 0.5;
};

struct Overlay {
  std::string title;
  Image camera;  // left panel ("no camera image" when empty)
  Image crop;    // middle panel, trajectories drawn on it (omitted when empty)
  CropGeometry geometry;
  std::vector<Trajectory> trajectories;
  int panel_height = 360;  // pixels of each panel
};

// Pixel of the crop image an ego-frame point falls on (see CropGeometry).
inline void crop_pixel(const CropGeometry& g, int width, int height, double x, double y, double& u, double& v) {
  u = g.ego_u * width + x / g.resolution_m_per_px;
  v = g.ego_v * height - y / g.resolution_m_per_px;
}

// PNG bytes: camera image, crop with the trajectories, and a top-down chart of the same
// trajectories (x forward to the right, y left upwards, equal aspect), side by side.
std::vector<std::uint8_t> render_overlay(const Overlay& o);

// Decodes a PNG written by render_* (for tests and the report): BGR rows.
Image decode_png(const std::vector<std::uint8_t>& png);

// Writes bytes atomically (core/fs: temporary name, then rename).
void write_png(const std::filesystem::path& path, const std::vector<std::uint8_t>& png);

}  // namespace dgkit::metrics::plot
