// World construction: the road surface (rasterize's CGAL union), lane markings along the
// graph's ways, kerbs along the surface boundary, land use as ground triangles and buildings
// extruded from their footprints, all in one Embree scene.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dgkit/core/error.hpp"
#include "dgkit/rasterize/embree_device.hpp"
#include "dgkit/rasterize/scene.hpp"
#include "world_impl.hpp"

namespace dgkit::synth {

namespace detail {

namespace {

using map::Vec2;

// Lane marking geometry (UK / German practice, rounded): metres.
constexpr double kLineWidth = 0.12;
constexpr double kEdgeLineWidth = 0.15;
constexpr double kEdgeInset = 0.3;  // edge line centre from the carriageway edge
constexpr double kDash = 3.0, kDashPeriod = 9.0;
constexpr double kMarkedWidth = 5.0;        // narrower carriageways get no markings
constexpr double kJunctionClearance = 1.0;  // markings stop this far before a junction's roads

struct Mesh {
  std::vector<float> vertices;    // x, y, z
  std::vector<unsigned> indices;  // 3 or 4 per primitive
  std::size_t indices_count() const { return indices.size(); }
};

void add_triangle(Mesh& m, const std::array<Eigen::Vector3f, 3>& p) {
  const auto base = static_cast<unsigned>(m.vertices.size() / 3);
  for (const auto& v : p) m.vertices.insert(m.vertices.end(), {v.x(), v.y(), v.z()});
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
}

void add_quad(Mesh& m, const std::array<Eigen::Vector3f, 4>& p) {
  const auto base = static_cast<unsigned>(m.vertices.size() / 3);
  for (const auto& v : p) m.vertices.insert(m.vertices.end(), {v.x(), v.y(), v.z()});
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base + 3});
}

Eigen::Vector3f at(Vec2 p, double z) {
  return {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(z)};
}

// A flat strip from a + t0*d to a + t1*d at lateral offset `off` (left of d), given width.
void add_strip(Mesh& m, Vec2 a, Vec2 d, Vec2 n, double t0, double t1, double off, double width) {
  const double l = off - width / 2, r = off + width / 2;
  auto p = [&](double t, double o) { return at({a.x + d.x * t + n.x * o, a.y + d.y * t + n.y * o}, kMarkingZ); };
  add_quad(m, {p(t0, l), p(t1, l), p(t1, r), p(t0, r)});
}

Mesh lane_markings(const map::RoadGraph& g) {
  // Junctions are nodes with three or more distinct neighbours (two ways joined end to end are
  // one road); markings stop short of them by the widest road there plus a clearance.
  std::vector<std::vector<std::uint32_t>> neighbours(g.nodes.size());
  std::vector<double> half_width(g.nodes.size(), 0.0);
  auto link = [&](std::uint32_t a, std::uint32_t b) {
    auto& n = neighbours[a];
    if (a != b && std::find(n.begin(), n.end(), b) == n.end()) n.push_back(b);
  };
  for (const auto& w : g.ways)
    for (std::size_t i = 0; i < w.nodes.size(); ++i) {
      half_width[w.nodes[i]] = std::max(half_width[w.nodes[i]], w.width_m / 2);
      if (i + 1 < w.nodes.size()) {
        link(w.nodes[i], w.nodes[i + 1]);
        link(w.nodes[i + 1], w.nodes[i]);
      }
    }
  auto trim = [&](std::uint32_t n) { return neighbours[n].size() > 2 ? half_width[n] + kJunctionClearance : 0.0; };

  Mesh m;
  for (const auto& w : g.ways) {
    if (w.width_m < kMarkedWidth || w.cls == map::RoadClass::kService || w.cls == map::RoadClass::kTrack) continue;
    const int lanes = w.lanes > 0 ? w.lanes : (w.direction == map::Direction::kBoth ? 2 : 1);
    double s = 0.0;  // distance along the way at the segment start (dash phase)
    for (std::size_t i = 0; i + 1 < w.nodes.size(); ++i) {
      const Vec2 a = g.nodes[w.nodes[i]], b = g.nodes[w.nodes[i + 1]];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (len < 1e-6) continue;
      const Vec2 d{(b.x - a.x) / len, (b.y - a.y) / len}, n{-d.y, d.x};
      const double t0 = trim(w.nodes[i]), t1 = len - trim(w.nodes[i + 1]);
      if (t1 - t0 > 0.5) {
        for (double side : {-1.0, 1.0})
          add_strip(m, a, d, n, t0, t1, side * (w.width_m / 2 - kEdgeInset), kEdgeLineWidth);
        std::vector<double> dividers;  // lateral offsets of dashed lane dividers
        for (int k = 1; k < lanes; ++k) dividers.push_back(-w.width_m / 2 + k * w.width_m / lanes);
        for (double off : dividers) {
          // Dashes [k P, k P + D] in way distance, clipped to [t0, t1] of this segment.
          const double from = s + t0, to = s + t1;
          for (double k = std::floor(from / kDashPeriod); k * kDashPeriod < to; k += 1.0) {
            const double d0 = std::max(from, k * kDashPeriod), d1 = std::min(to, k * kDashPeriod + kDash);
            if (d1 - d0 > 0.05) add_strip(m, a, d, n, d0 - s, d1 - s, off, kLineWidth);
          }
        }
      }
      s += len;
    }
  }
  return m;
}

std::uint32_t object_of(std::int64_t osm_id) {
  return static_cast<std::uint32_t>(splitmix64(static_cast<std::uint64_t>(osm_id)) >> 32);
}

Material material_of(map::AreaKind k) {
  switch (k) {
    case map::AreaKind::kGrass: return Material::kGrass;
    case map::AreaKind::kForest: return Material::kForest;
    case map::AreaKind::kWater: return Material::kWater;
    case map::AreaKind::kPaved: return Material::kPaved;
    case map::AreaKind::kBuilding: return Material::kPaved;  // a footprint on the ground
  }
  return Material::kGround;
}

void attach(RTCDevice dev, RTCScene scene, const Mesh& m, bool quads, unsigned id) {
  if (m.indices.empty()) return;
  const unsigned per = quads ? 4 : 3;
  RTCGeometry geom = rtcNewGeometry(dev, quads ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), m.vertices.size() / 3));
  std::copy(m.vertices.begin(), m.vertices.end(), v);
  auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                            quads ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3,
                                                            per * sizeof(unsigned), m.indices.size() / per));
  std::copy(m.indices.begin(), m.indices.end(), ix);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, id);
  rtcReleaseGeometry(geom);
}

}  // namespace

WorldImpl::WorldImpl(map::RoadGraph graph, std::vector<map::Area> buildings, std::vector<map::Area> land,
                     const WorldOptions& opts)
    : graph_(std::move(graph)) {
  rasterize::set_denormal_flags_for_this_thread();
  const rasterize::RoadSurface surface = rasterize::build_road_surface(graph_);

  Mesh road, kerbs, lands, walls, roofs;
  for (const auto& t : surface.triangles) add_triangle(road, {at(t.a, 0), at(t.b, 0), at(t.c, 0)});
  prims_[kRoadGeom].assign(surface.triangles.size(), {Material::kRoad, 0});
  if (opts.kerb_height_m > 0) {
    for (const auto& s : surface.boundary)
      add_quad(kerbs, {at(s.a, 0), at(s.b, 0), at(s.b, opts.kerb_height_m), at(s.a, opts.kerb_height_m)});
    prims_[kKerbGeom].assign(surface.boundary.size(), {Material::kKerb, 0});
  }
  for (const auto& l : land)
    for (const auto& t : triangulate(l.outer, l.holes)) {
      add_triangle(lands, {at(t[0], kLandZ), at(t[1], kLandZ), at(t[2], kLandZ)});
      prims_[kLandGeom].push_back({material_of(l.kind), object_of(l.osm_id)});
    }

  std::size_t kept = 0;
  for (const auto& b : buildings) {
    const double h = b.height_m > 0 ? b.height_m
                     : b.levels > 0 ? b.levels * opts.level_height_m
                                    : opts.default_building_height_m;
    const double z0 = b.min_height_m < h ? b.min_height_m : 0.0;
    const Primitive wall{Material::kWall, object_of(b.osm_id)};
    const Primitive roof{Material::kRoof, wall.object};
    std::size_t prims = 0;
    auto ring_walls = [&](const std::vector<Vec2>& ring) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Vec2 p = ring[i], q = ring[(i + 1) % ring.size()];
        add_quad(walls, {at(p, z0), at(q, z0), at(q, h), at(p, h)});
        prims_[kWallGeom].push_back(wall);
        ++prims;
      }
    };
    ring_walls(b.outer);
    for (const auto& hole : b.holes) ring_walls(hole);
    for (const auto& t : triangulate(b.outer, b.holes)) {
      add_triangle(roofs, {at(t[0], h), at(t[1], h), at(t[2], h)});
      prims_[kRoofGeom].push_back(roof);
      ++prims;
    }
    if (prims > 0) ++kept;
  }
  stats_.road_triangles = surface.triangles.size();
  stats_.buildings = kept;
  stats_.building_triangles = walls.indices_count() / 4 * 2 + roofs.indices_count() / 3;
  stats_.land_triangles = lands.indices_count() / 3;
  stats_.kerb_quads = kerbs.indices_count() / 4;

  const Mesh markings = lane_markings(graph_);
  stats_.marking_quads = markings.indices_count() / 4;
  prims_[kMarkingGeom].assign(stats_.marking_quads, {Material::kMarking, 0});

  device_ = rasterize::new_embree_device();
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  attach(device_, scene_, road, false, kRoadGeom);
  attach(device_, scene_, lands, false, kLandGeom);
  attach(device_, scene_, markings, true, kMarkingGeom);
  attach(device_, scene_, kerbs, true, kKerbGeom);
  attach(device_, scene_, walls, true, kWallGeom);
  attach(device_, scene_, roofs, false, kRoofGeom);
  rtcCommitScene(scene_);
  rasterize::check_embree(device_, "building the world scene");
}

WorldImpl::~WorldImpl() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

}  // namespace detail

std::shared_ptr<const World> World::from_parts(map::RoadGraph graph, std::vector<map::Area> buildings,
                                               std::vector<map::Area> land, const WorldOptions& opts) {
  return std::make_shared<detail::WorldImpl>(std::move(graph), std::move(buildings), std::move(land), opts);
}

std::shared_ptr<const World> World::from_osm(const std::filesystem::path& osm, const LocalFrame& frame,
                                             const WorldOptions& opts) {
  map::RoadGraph g = map::read_osm(osm, frame);
  map::Areas areas = map::read_osm_areas(osm, frame);
  return from_parts(std::move(g), std::move(areas.buildings), std::move(areas.land), opts);
}

CameraPose camera_pose(const Eigen::Vector3d& vehicle_xyz, double yaw, double pitch, double roll,
                       const CameraMount& mount) {
  // Camera axes (x right, y down, z forward) in the vehicle frame (x forward, y left, z up),
  // then the mount's pitch down (about the vehicle's y axis, positive tilts x towards -z).
  Eigen::Matrix3d vehicle_camera;
  vehicle_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d mount_rot =
      Eigen::AngleAxisd(mount.pitch_down_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // Vehicle attitude: yaw about z, pitch about y (positive = nose down), roll about x.
  const Eigen::Matrix3d world_vehicle =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  CameraPose p;
  p.R_world_camera = world_vehicle * mount_rot * vehicle_camera;
  p.position = vehicle_xyz + world_vehicle * Eigen::Vector3d(mount.forward_m, mount.left_m, mount.height_m);
  return p;
}

}  // namespace dgkit::synth
