#pragma once
// The world behind render.hpp's World: geometry, per-primitive materials and the Embree scene.
// Private to synth/src (world.cpp builds it, render*.cpp trace it).
#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <vector>

#include "dgkit/rasterize/surface.hpp"
#include "dgkit/synth/render.hpp"

namespace dgkit::synth::detail {

// Embree geometry ids, in the order world.cpp attaches them.
enum Geom : unsigned {
  kRoadGeom = 0,     // road surface triangles, z = 0
  kLandGeom = 1,     // land use triangles, z = kLandZ (under the road)
  kMarkingGeom = 2,  // lane marking quads, z = kMarkingZ
  kKerbGeom = 3,     // vertical kerb quads along the road boundary
  kWallGeom = 4,     // building walls (quads)
  kRoofGeom = 5,     // building roofs (triangles)
  kGeomCount = 6,
};
// Heights of the flat layers (m). The road surface is at z = 0; land use a little under it and
// the infinite ground plane (not in the scene: the renderer intersects it analytically where a
// ray misses everything) under that, so the nearest hit is always the layer on top. The gaps
// are smaller than the renderer's secondary-ray offset (2 cm), so shadow and reflection rays
// of a lower layer start above the road plane and never hit its underside.
inline constexpr double kMarkingZ = 0.01;
inline constexpr double kLandZ = -0.01;
inline constexpr double kGroundZ = -0.015;

enum class Material : std::uint8_t {
  kRoad,
  kMarking,
  kKerb,
  kWall,
  kRoof,
  kGrass,
  kForest,
  kPaved,
  kWater,
  kGround,
  kSky,
  // Moving parts (render.hpp's PartMaterial, same order from kPaint on).
  kPaint,
  kGlass,
  kMetal,
  kTyre,
  kLampOff,
  kLampRed,
  kLampAmber,
  kLampGreen,
  kBrakeLight,
  kPartMarking,
};

// What one Embree primitive is: its material and the object it belongs to (a stable hash of
// the building's OSM id for walls and roofs, the land area's for land; 0 otherwise).
struct Primitive {
  Material material = Material::kGround;
  std::uint32_t object = 0;
};

// splitmix64 (Steele, Lea, Flood 2014): the counter-based hash behind every seeded choice.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
// Uniform in [0, 1) from the top 53 bits.
inline double uniform01(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Triangles of a polygon with holes (CGAL constrained Delaunay, faces inside only).
std::vector<std::array<map::Vec2, 3>> triangulate(const std::vector<map::Vec2>& outer,
                                                  const std::vector<std::vector<map::Vec2>>& holes);

// The moving parts of one frame as an Embree scene of their own (render_parts.cpp), traced
// beside the world's: 12 triangles a box, so triangle i belongs to parts[i / 12].
class PartScene {
 public:
  PartScene(RTCDevice device, const std::vector<Part>& parts);
  ~PartScene();
  PartScene(const PartScene&) = delete;
  PartScene& operator=(const PartScene&) = delete;
  RTCScene scene() const { return scene_; }  // nullptr without parts
  const Part& part(unsigned prim) const { return parts_[prim / 12]; }

 private:
  std::vector<Part> parts_;
  RTCScene scene_ = nullptr;
};

class WorldImpl final : public World {
 public:
  WorldImpl(map::RoadGraph graph, std::vector<map::Area> buildings, std::vector<map::Area> land,
            const WorldOptions& opts);
  ~WorldImpl() override;
  WorldImpl(const WorldImpl&) = delete;
  WorldImpl& operator=(const WorldImpl&) = delete;
  const map::RoadGraph& graph() const override { return graph_; }
  const WorldStats& stats() const override { return stats_; }

  RTCScene scene() const { return scene_; }
  RTCDevice device() const { return device_; }
  const Primitive& primitive(unsigned geom, unsigned prim) const { return prims_[geom][prim]; }

 private:
  map::RoadGraph graph_;
  WorldStats stats_;
  std::array<std::vector<Primitive>, kGeomCount> prims_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace dgkit::synth::detail
