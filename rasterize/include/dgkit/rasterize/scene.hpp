#pragma once
// An Embree 3 scene over the road surface (triangles) and its edges (segments, as user
// geometry): rtcPointQuery with a sphere around a crop window returns the primitives whose
// bounds reach it, in O(log n + k), so a crop's cost depends on the window, not the city.
// No Embree types here (src/scene.cpp).
#include <cstdint>
#include <memory>
#include <vector>

#include "dgkit/rasterize/surface.hpp"

namespace dgkit::rasterize {

struct Candidates {
  std::vector<std::uint32_t> triangles;  // indices into RoadSurface::triangles, ascending
  std::vector<std::uint32_t> edges;      // indices into RoadSurface::boundary, ascending
};

class Scene {
 public:
  explicit Scene(RoadSurface surface);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  const RoadSurface& surface() const { return surface_; }
  // Primitives whose bounds intersect the disc (center, radius); thread-safe.
  void query(Vec2 center, double radius, Candidates& out) const;

 private:
  struct Impl;
  RoadSurface surface_;
  std::unique_ptr<Impl> impl_;
};

// Flush-to-zero and denormals-are-zero for the calling thread, as Embree asks. Call once per
// thread before queries (cheap; the batch calls it per task).
void set_denormal_flags_for_this_thread();

}  // namespace dgkit::rasterize
