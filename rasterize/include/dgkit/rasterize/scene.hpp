#pragma once
// The road surface as crops query it: primitives (triangles of the surface, segments of its
// edges) whose bounds reach a disc around the crop window, so a crop's cost depends on the
// window, not the city. Two kinds of scene:
//   - lazily tiled (Scene(graph)): the map's ways are bucketed by the square tiles
//     (SceneOptions::tile_m) their buffered segments reach; a tile's surface is built the first
//     time a query reaches it (build_surface_in: the union of only the polygons reaching the
//     tile, clipped to it) and kept. Setup grows with what is drawn, not with the map.
//   - whole (Scene(surface)): a surface built beforehand (build_road_surface, tile_surface),
//     in one Embree 3 BVH (rtcPointQuery, O(log n + k)).
// No Embree or CGAL types here (src/scene.cpp, src/scene_tiles.cpp, src/surface.cpp).
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {

// A query's primitives, each once, in no particular order: coverage adds integers, so no output
// byte depends on the order (coverage.hpp). The pointers stay valid as long as the scene.
struct Candidates {
  std::vector<const Triangle*> triangles;
  std::vector<const OutlineEdge*> outline;  // the road layer's crossings, the edge layer's kerbs
};

struct SceneOptions {
  // Side of a lazily built tile (m). 256 m: a default crop's window (a 224 m disc) reaches at
  // most 2 x 2 tiles, and a tile's union costs tens of ms (docs/dgraster.md#map-size).
  double tile_m = 256.0;
  SurfaceOptions surface;
  // Empty when valid, else a message naming the field, its value and the rule.
  std::string check() const;
};

struct SceneStats {
  std::size_t tiles = 0;        // tiles some road reaches (1 for a whole surface)
  std::size_t tiles_built = 0;  // of those, built so far
  std::size_t triangles = 0;    // in the built tiles
  std::size_t edges = 0;        // kerb edges (outline edges the edge layer draws) in the built tiles
};

class Scene {
 public:
  // A whole surface, built beforehand, in one BVH.
  explicit Scene(RoadSurface surface);
  // Lazily tiled over g's drivable ways; g must outlive the scene. Throws UsageError for
  // invalid options.
  explicit Scene(const RoadGraph& g, const SceneOptions& opts = {});
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // Primitives whose bounds intersect the disc (center, radius); thread-safe (a tile is
  // built once, by the first query that reaches it; others reaching it meanwhile wait).
  void query(Vec2 center, double radius, Candidates& out) const;
  // The same, but triangles only where they reach the disc (triangles_center,
  // triangles_radius): crops need them only over the window's left side (coverage.hpp,
  // add_left_border). A lazily tiled scene looks for them in the tiles the first disc reaches
  // (every triangle meeting a point of the first disc is found).
  void query(Vec2 center, double radius, Vec2 triangles_center, double triangles_radius, Candidates& out) const;
  SceneStats stats() const;

 private:
  struct Impl;
  class Tiles;
  std::unique_ptr<Impl> impl_;    // whole
  std::unique_ptr<Tiles> tiles_;  // lazily tiled
};

// Flush-to-zero and denormals-are-zero for the calling thread, as Embree asks. Call once per
// thread before queries (cheap; the batch calls it per task).
void set_denormal_flags_for_this_thread();

}  // namespace dgkit::rasterize
