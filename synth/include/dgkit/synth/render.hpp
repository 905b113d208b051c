#pragma once
// The synthetic world of dgsynth and its front camera (Embree ray casting, behind this header).
//
// World: roads (the rasterize road graph and its CGAL surface, lane markings along it),
// buildings extruded from OSM footprints (height=*, building:levels=* or a default) and land
// use, all from one OSM file, in a LocalFrame (ENU metres, z up).
// Renderer: a pinhole camera in that world, one of the named domain styles (light, sun, sky,
// fog, rain, wet road, exposure, and the domain's camera model and mounting).
//
// Ownership: this header and synth/src/{world,render,style}*.cpp belong to the renderer; the
// vehicle simulation and the raw-format writers (synth/src/{drive,writers}*.cpp) only call it.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "dgkit/core/camera.hpp"
#include "dgkit/core/geodesy.hpp"
#include "dgkit/map/areas.hpp"
#include "dgkit/map/graph.hpp"

namespace dgkit::synth {

// Pinhole intrinsics in pixels, image size in pixels: core's (dgkit/core/camera.hpp), whose
// resize rule the converters' stored images follow too.
using CameraModel = CameraIntrinsics;

// Where the camera sits on the vehicle: metres in the vehicle frame (x forward, y left, z up;
// origin = the point whose pose the logs record, projected onto the ground), and its pitch
// down from horizontal.
struct CameraMount {
  double forward_m = 1.5, left_m = 0.0, height_m = 1.5;
  double pitch_down_rad = 0.0;
};

// A domain style. Everything that differs between domains for a vision model lives here.
struct Style {
  std::string name;    // "robotcar", "kitti", "ClearNoon", ...
  CameraModel camera;  // the domain's native camera
  CameraMount mount;
  // Appearance (the renderer documents each in docs/dgsynth-render.md).
  Eigen::Vector3d sun_dir_enu{0.3, 0.2, 0.9};  // towards the sun, unit
  double sun_intensity = 1.0, ambient = 0.3;
  Eigen::Vector3d sun_color{1.0, 1.0, 1.0};  // linear RGB tint of the sun (and its glow)
  Eigen::Vector3d sky_zenith{0.35, 0.55, 0.9}, sky_horizon{0.75, 0.8, 0.9};  // linear RGB
  double fog_density = 0.0;                                                  // 1/m, exponential
  Eigen::Vector3d fog_color{0.8, 0.8, 0.8};
  double rain = 0.0;         // 0..1, streaks and contrast loss
  double wet = 0.0;          // 0..1, road reflectance / specular
  double exposure = 1.0;     // linear gain before the tone curve
  double noise_sigma = 0.0;  // sensor noise, in 8-bit units
};

// The same camera at another resolution (factor 0.25: a quarter of the width and height), for
// fast previews: focal lengths scale, the principal point keeps its place in the image.
CameraModel scaled(const CameraModel& camera, double factor);
// A CARLA-style camera: fx = fy = w / (2 tan(fov / 2)), principal point at the centre.
CameraModel camera_from_fov(int width, int height, double horizontal_fov_deg);

// Names of the built-in styles: at least robotcar, kitti, ClearNoon, WetCloudySunset,
// HardRainSunset, HeavyFogMorning.
std::vector<std::string> style_names();
// The named style; throws UsageError listing the names when unknown.
const Style& style(std::string_view name);

struct WorldOptions {
  double default_building_height_m = 10.0;
  double level_height_m = 3.0;
  // Added by the renderer: kerb faces along the road boundary (m high; 0: no kerbs).
  double kerb_height_m = 0.12;
};

struct WorldStats {
  std::size_t road_triangles = 0, buildings = 0, building_triangles = 0, marking_quads = 0;
  // Added by the renderer:
  std::size_t land_triangles = 0, kerb_quads = 0;
};

class World {
 public:
  // Reads the OSM file once (roads through map::read_osm, buildings/land use through the
  // same libosmium reader module) and builds the Embree scene. Throws DataError naming the file.
  static std::shared_ptr<const World> from_osm(const std::filesystem::path& osm, const LocalFrame& frame,
                                               const WorldOptions& opts = {});
  // The same from parts already in the frame (tests, synthetic worlds): the graph must be
  // finalized; its road surface is built here.
  // buildings: AreaKind::kBuilding areas, land: the others (as read_osm_areas returns them).
  static std::shared_ptr<const World> from_parts(map::RoadGraph graph, std::vector<map::Area> buildings,
                                                 std::vector<map::Area> land, const WorldOptions& opts = {});
  virtual ~World() = default;
  virtual const map::RoadGraph& graph() const = 0;
  virtual const WorldStats& stats() const = 0;
};

// Camera pose in the world: position (ENU m) and rotation mapping camera axes (OpenCV: x right,
// y down, z forward) to ENU.
struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_camera = Eigen::Matrix3d::Identity();
};

// The camera pose of a vehicle at (x, y, z of the ground point, yaw, pitch, roll; ENU, yaw 0 =
// east, counter-clockwise) with the given mount.
CameraPose camera_pose(const Eigen::Vector3d& vehicle_xyz, double yaw, double pitch, double roll,
                       const CameraMount& mount);

struct RenderStats {
  std::uint64_t rays = 0;
  double seconds = 0.0;
};

// Renders one BGR 8-bit image (camera.height x camera.width). Deterministic for a given seed
// (noise, rain streaks), independent of the thread count. Parallel over tiles (TBB), ray
// packets. `camera` may differ from style.camera (lower resolution for the demo).
cv::Mat render(const World& world, const CameraPose& pose, const CameraModel& camera, const Style& style,
               std::uint64_t seed, RenderStats* stats = nullptr);

// Things of the world that move or change between frames (the lights and vehicles of
// traffic.hpp, traffic_parts): boxes with a material each. Lit lamps emit light (they are as
// bright at dusk as at noon and show in wet roads); other parts are shaded like the world and
// cast shadows.
enum class PartMaterial : std::uint8_t {
  kPaint,    // vehicle body, a colour per object (palette of 8)
  kGlass,    // windows
  kMetal,    // poles, mast arms, lamp housings
  kTyre,     // tyres and bumpers
  kLampOff,  // an unlit lamp
  kLampRed,  // lit lamps of a traffic light
  kLampAmber,
  kLampGreen,
  kBrakeLight,  // lit brake lights
  kMarking,     // paint on the road (stop lines)
};
struct Part {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // ENU m
  double yaw = 0.0;                                  // the box's length axis, rad (ENU, 0 = east)
  Eigen::Vector3d size = Eigen::Vector3d::Ones();    // length, width, height (m)
  PartMaterial material = PartMaterial::kMetal;
  std::uint32_t object = 0;  // the colour of kPaint (palette index)
};

// How rays are traced (the result is the same; the bench compares the speed).
enum class TraceMode {
  kPacket8,  // rtcIntersect8 / rtcOccluded8 on 8 neighbouring pixels (what render() uses)
  kSingle,   // rtcIntersect1 / rtcOccluded1, one ray at a time (the bench's baseline)
};
struct RenderOptions {
  TraceMode trace = TraceMode::kPacket8;
};
cv::Mat render(const World& world, const CameraPose& pose, const CameraModel& camera, const Style& style,
               std::uint64_t seed, const RenderOptions& opts, RenderStats* stats = nullptr);
// The same with the moving parts of this frame (no parts: the image above, bit for bit).
cv::Mat render(const World& world, const CameraPose& pose, const CameraModel& camera, const Style& style,
               std::uint64_t seed, const std::vector<Part>& parts, const RenderOptions& opts,
               RenderStats* stats = nullptr);

}  // namespace dgkit::synth
