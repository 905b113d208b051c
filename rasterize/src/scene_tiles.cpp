// Lazily tiled road surface: ways bucketed by tile at construction, a tile's surface built
// (CGAL, in surface.cpp) by the first query reaching it.
#include "scene_tiles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dgkit/core/error.hpp"

namespace dgkit::rasterize {

namespace {

// Polygons whose bounds come this close to a tile take part in its union (m): every polygon
// that reaches the closed tile, with room for rounding.
constexpr double kMargin = 1.0;

Box expanded(const Box& b, double m) { return {b.min_x - m, b.min_y - m, b.max_x + m, b.max_y + m}; }

Box bounds_of(const Vec2* p, std::size_t n) {
  Box b{p[0].x, p[0].y, p[0].x, p[0].y};
  for (std::size_t i = 1; i < n; ++i) {
    b.min_x = std::min(b.min_x, p[i].x);
    b.min_y = std::min(b.min_y, p[i].y);
    b.max_x = std::max(b.max_x, p[i].x);
    b.max_y = std::max(b.max_y, p[i].y);
  }
  return b;
}

bool overlaps(const Box& a, const Box& b) {
  return a.min_x <= b.max_x && b.min_x <= a.max_x && a.min_y <= b.max_y && b.min_y <= a.max_y;
}

// Does segment a-b meet the closed box (Liang-Barsky)?
bool segment_meets(Vec2 a, Vec2 b, const Box& box) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  double t0 = 0.0, t1 = 1.0;
  const auto clip = [&](double p, double q) {
    if (p == 0.0) return q >= 0.0;
    const double r = q / p;
    if (p < 0.0)
      t0 = std::max(t0, r);
    else
      t1 = std::min(t1, r);
    return t0 <= t1;
  };
  return clip(-dx, a.x - box.min_x) && clip(dx, box.max_x - a.x) && clip(-dy, a.y - box.min_y) &&
         clip(dy, box.max_y - a.y);
}

Box tile_box(std::int64_t ix, std::int64_t iy, double s) {
  const auto d = [](std::int64_t i) { return static_cast<double>(i); };
  return {d(ix) * s, d(iy) * s, d(ix + 1) * s, d(iy + 1) * s};
}

template <class T>
bool disc_reaches(const T& b, Vec2 c, double r2) {
  const double dx = std::max({static_cast<double>(b.min_x) - c.x, 0.0, c.x - static_cast<double>(b.max_x)});
  const double dy = std::max({static_cast<double>(b.min_y) - c.y, 0.0, c.y - static_cast<double>(b.max_y)});
  return dx * dx + dy * dy <= r2;
}

}  // namespace

std::string SceneOptions::check() const {
  if (!(tile_m >= 1.0 && tile_m <= 100000.0)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", tile_m);
    return std::string("tile_m = ") + buf + ": must be in [1, 100000] m";
  }
  if (surface.disc_sides < 3 || surface.disc_sides > 256)
    return "surface.disc_sides = " + std::to_string(surface.disc_sides) + ": must be 3..256";
  return {};
}

Scene::Tiles::Tiles(const RoadGraph& g, const SceneOptions& opts) : g_(g), opts_(opts) {
  throw_if_invalid(opts.check());
  for (std::uint32_t w = 0; w < g.ways.size(); ++w) bucket(w);
}

std::uint64_t Scene::Tiles::key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) | static_cast<std::uint32_t>(iy);
}

Scene::Tiles::Tile& Scene::Tiles::tile_at(std::int64_t ix, std::int64_t iy) {
  auto& t = tiles_[key(ix, iy)];
  if (!t) {
    t = std::make_unique<Tile>();
    t->box = tile_box(ix, iy, opts_.tile_m);
    if (max_ix_ < min_ix_) min_ix_ = max_ix_ = ix, min_iy_ = max_iy_ = iy;
    min_ix_ = std::min(min_ix_, ix), max_ix_ = std::max(max_ix_, ix);
    min_iy_ = std::min(min_iy_, iy), max_iy_ = std::max(max_iy_, iy);
  }
  return *t;
}

// The way goes to every tile that one of its segments, buffered by half its width (and the
// margin), reaches: the segment meets the tile grown by that much.
void Scene::Tiles::bucket(std::uint32_t way) {
  const Way& w = g_.ways[way];
  if (w.nodes.empty()) return;
  const double reach = 0.5 * w.width_m + kMargin, s = opts_.tile_m;
  for (std::size_t i = 0; i + 1 < std::max<std::size_t>(w.nodes.size(), 2); ++i) {
    const Vec2 a = g_.nodes[w.nodes[i]], b = g_.nodes[w.nodes[std::min(i + 1, w.nodes.size() - 1)]];
    if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y))
      throw DataError("road graph: way " + std::to_string(w.osm_id) + " has a node at a non-finite position");
    const Vec2 ab[2] = {a, b};
    const Box bb = expanded(bounds_of(ab, 2), reach);
    const auto iy0 = static_cast<std::int64_t>(std::floor(bb.min_y / s)),
               iy1 = static_cast<std::int64_t>(std::floor(bb.max_y / s));
    const auto ix0 = static_cast<std::int64_t>(std::floor(bb.min_x / s)),
               ix1 = static_cast<std::int64_t>(std::floor(bb.max_x / s));
    for (auto iy = iy0; iy <= iy1; ++iy)
      for (auto ix = ix0; ix <= ix1; ++ix) {
        const Box tb = tile_box(ix, iy, s);
        if (!segment_meets(a, b, expanded(tb, reach))) continue;
        Tile& t = tile_at(ix, iy);
        if (t.ways.empty() || t.ways.back() != way) t.ways.push_back(way);
      }
  }
}

void Scene::Tiles::build(Tile& t) const {
  const Box reach = expanded(t.box, kMargin);
  std::vector<std::vector<Vec2>> polygons;
  std::vector<Vec2> line;
  for (const std::uint32_t wi : t.ways) {
    const Way& w = g_.ways[wi];
    line.clear();
    for (const auto n : w.nodes) line.push_back(g_.nodes[n]);
    for (auto& p : buffer_polyline(line, 0.5 * w.width_m, opts_.surface))
      if (overlaps(bounds_of(p.data(), p.size()), reach)) polygons.push_back(std::move(p));
  }
  t.surface = build_surface_in(polygons, t.box);
  const auto to_bounds = [](const Box& b) {
    // Rounded outwards to float, so a float box never misses what the double one reaches.
    return Bounds{std::nextafter(static_cast<float>(b.min_x), -HUGE_VALF),
                  std::nextafter(static_cast<float>(b.min_y), -HUGE_VALF),
                  std::nextafter(static_cast<float>(b.max_x), HUGE_VALF),
                  std::nextafter(static_cast<float>(b.max_y), HUGE_VALF)};
  };
  for (const auto& tr : t.surface.triangles) {
    const Vec2 p[3] = {tr.a, tr.b, tr.c};
    t.triangle_bounds.push_back(to_bounds(bounds_of(p, 3)));
  }
  for (const auto& e : t.surface.outline) {
    const Vec2 p[2] = {e.a, e.b};
    t.outline_bounds.push_back(to_bounds(bounds_of(p, 2)));
  }
  built_.fetch_add(1);
  triangles_.fetch_add(t.surface.triangles.size());
  edges_.fetch_add(kerb_edges(t.surface.outline));
}

void Scene::Tiles::query(Vec2 c, double radius, Vec2 tc, double tr, Candidates& out) const {
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(radius) || tiles_.empty()) return;
  const double s = opts_.tile_m, r2 = radius * radius, tr2 = tr * tr;
  const auto cell = [&](double v, std::int64_t lo, std::int64_t hi) {
    return std::clamp(static_cast<std::int64_t>(std::floor(std::clamp(v / s, -1e15, 1e15))), lo - 1, hi + 1);
  };
  const std::int64_t ix0 = cell(c.x - radius, min_ix_, max_ix_), ix1 = cell(c.x + radius, min_ix_, max_ix_);
  const std::int64_t iy0 = cell(c.y - radius, min_iy_, max_iy_), iy1 = cell(c.y + radius, min_iy_, max_iy_);
  for (std::int64_t iy = iy0; iy <= iy1; ++iy)
    for (std::int64_t ix = ix0; ix <= ix1; ++ix) {
      const auto it = tiles_.find(key(ix, iy));
      if (it == tiles_.end()) continue;
      Tile& t = *it->second;
      if (!disc_reaches(t.box, c, r2)) continue;
      std::call_once(t.once, [&] { build(t); });
      for (std::size_t i = 0; i < t.triangle_bounds.size(); ++i)
        if (disc_reaches(t.triangle_bounds[i], tc, tr2)) out.triangles.push_back(&t.surface.triangles[i]);
      for (std::size_t i = 0; i < t.outline_bounds.size(); ++i)
        if (disc_reaches(t.outline_bounds[i], c, r2)) out.outline.push_back(&t.surface.outline[i]);
    }
}

SceneStats Scene::Tiles::stats() const { return {tiles_.size(), built_.load(), triangles_.load(), edges_.load()}; }

}  // namespace dgkit::rasterize
