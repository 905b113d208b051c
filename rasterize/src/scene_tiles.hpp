#pragma once
// The lazily tiled scene behind Scene(graph) (internal to dgkit::rasterize).
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "dgkit/rasterize/scene.hpp"

namespace dgkit::rasterize {

class Scene::Tiles {
 public:
  Tiles(const RoadGraph& g, const SceneOptions& opts);
  // Tiles the first disc reaches; their outline edges reaching it, their triangles reaching
  // the second.
  void query(Vec2 center, double radius, Vec2 triangles_center, double triangles_radius, Candidates& out) const;
  SceneStats stats() const;

 private:
  struct Bounds {
    float min_x, min_y, max_x, max_y;
  };
  struct Tile {
    Box box;
    std::vector<std::uint32_t> ways;  // ways with a buffered segment reaching the tile
    std::once_flag once;
    RoadSurface surface;  // set once, by build
    std::vector<Bounds> triangle_bounds, outline_bounds;
  };
  static std::uint64_t key(std::int64_t ix, std::int64_t iy);
  Tile& tile_at(std::int64_t ix, std::int64_t iy);
  void bucket(std::uint32_t way);
  void build(Tile& t) const;

  const RoadGraph& g_;
  SceneOptions opts_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Tile>> tiles_;
  std::int64_t min_ix_ = 0, max_ix_ = -1, min_iy_ = 0, max_iy_ = -1;
  mutable std::atomic<std::size_t> built_{0}, triangles_{0}, edges_{0};
};

}  // namespace dgkit::rasterize
