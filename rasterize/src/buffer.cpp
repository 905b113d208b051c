// A polyline buffered by half its width: a rectangle per segment, a disc at the ends and bends
// (surface.hpp).
#include <cmath>
#include <vector>

#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {

void for_each_buffer_polygon(const std::vector<Vec2>& line, double hw, const SurfaceOptions& opts,
                             const std::function<void(const Vec2*, int)>& f) {
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 a = line[i], b = line[i + 1];
    const double dx = b.x - a.x, dy = b.y - a.y, l = std::hypot(dx, dy);
    if (l < 1e-6) continue;
    const double nx = -dy / l * hw, ny = dx / l * hw;
    const Vec2 rect[4] = {{a.x - nx, a.y - ny}, {b.x - nx, b.y - ny}, {b.x + nx, b.y + ny}, {a.x + nx, a.y + ny}};
    f(rect, 4);
  }
  // The disc's unit vertices once (counter-clockwise, half a side off the x axis).
  const int sides = opts.disc_sides;
  std::vector<Vec2> unit(static_cast<std::size_t>(sides)), disc(static_cast<std::size_t>(sides));
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / sides;
    unit[static_cast<std::size_t>(k)] = {std::cos(a), std::sin(a)};
  }
  for (std::size_t i = 0; i < line.size(); ++i) {
    bool need = i == 0 || i + 1 == line.size();
    if (!need) {
      const double h0 = std::atan2(line[i].y - line[i - 1].y, line[i].x - line[i - 1].x);
      const double h1 = std::atan2(line[i + 1].y - line[i].y, line[i + 1].x - line[i].x);
      need = std::abs(std::remainder(h1 - h0, 2 * M_PI)) > opts.bend_rad;
    }
    if (!need) continue;
    for (std::size_t k = 0; k < unit.size(); ++k) disc[k] = {line[i].x + hw * unit[k].x, line[i].y + hw * unit[k].y};
    f(disc.data(), sides);
  }
}

std::vector<std::vector<Vec2>> buffer_polyline(const std::vector<Vec2>& line, double hw, const SurfaceOptions& opts) {
  std::vector<std::vector<Vec2>> out;
  for_each_buffer_polygon(line, hw, opts, [&](const Vec2* p, int n) { out.emplace_back(p, p + n); });
  return out;
}

}  // namespace dgkit::rasterize
