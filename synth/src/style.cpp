// The built-in domain styles (docs/dgsynth-render.md#styles). Every number that differs between
// domains lives in this table; the renderer reads nothing else.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "dgkit/core/error.hpp"
#include "dgkit/synth/render.hpp"

namespace dgkit::synth {

namespace {

// Towards the sun from its azimuth (degrees clockwise from north, as almanacs give it) and
// elevation (degrees above the horizon), in ENU.
Eigen::Vector3d sun(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * std::numbers::pi / 180.0;
  const double el = elevation_deg * std::numbers::pi / 180.0;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

std::vector<Style> make_styles() {
  std::vector<Style> v;
  {  // Oxford RobotCar: overcast UK, Bumblebee XB3 centre (stereo_narrow_left model).
    Style s;
    s.name = "robotcar";
    s.camera = {1280, 960, 964.828979, 964.828979, 643.788025, 484.407990};
    s.mount = {1.7, 0.0, 1.7, 0.0};
    s.sun_dir_enu = sun(200.0, 25.0);
    s.sun_intensity = 0.25;
    s.sun_color = {0.95, 0.95, 1.0};
    s.ambient = 1.0;
    s.sky_zenith = {0.60, 0.63, 0.68};
    s.sky_horizon = {0.80, 0.81, 0.83};
    s.fog_density = 0.0025;
    s.fog_color = {0.74, 0.75, 0.77};
    s.wet = 0.25;
    s.exposure = 1.1;
    s.noise_sigma = 2.5;
    v.push_back(s);
  }
  // The same car and camera at other collection times (the paper trains on RobotCar runs of
  // different times: one environment each): a clear spring afternoon and a wet winter dusk.
  {
    Style s = v.front();
    s.name = "robotcar-sun";
    s.sun_dir_enu = sun(235.0, 38.0);
    s.sun_intensity = 1.9;
    s.sun_color = {1.0, 0.97, 0.9};
    s.ambient = 0.5;
    s.sky_zenith = {0.25, 0.45, 0.85};
    s.sky_horizon = {0.72, 0.80, 0.92};
    s.fog_density = 0.0012;
    s.fog_color = {0.75, 0.80, 0.90};
    s.wet = 0.0;
    s.exposure = 0.85;
    v.push_back(s);
  }
  {
    Style s = v.front();
    s.name = "robotcar-dusk";
    s.sun_dir_enu = sun(235.0, 3.0);
    s.sun_intensity = 0.45;
    s.sun_color = {1.0, 0.62, 0.38};
    s.ambient = 0.45;
    s.sky_zenith = {0.20, 0.24, 0.36};
    s.sky_horizon = {0.78, 0.55, 0.42};
    s.fog_density = 0.005;
    s.fog_color = {0.55, 0.48, 0.46};
    s.wet = 0.7;
    s.exposure = 1.6;
    s.noise_sigma = 4.5;
    v.push_back(s);
  }
  {  // KITTI raw 2011-09-26: sunny Karlsruhe, P_rect_02, camera 1.65 m above the road.
    Style s;
    s.name = "kitti";
    s.camera = {1242, 375, 721.5377, 721.5377, 609.5593, 172.854};
    s.mount = {1.08, 0.06, 1.65, 0.0};  // cam 2: 0.27 m ahead of the Velodyne, 0.81 m ahead of the OXTS unit
    s.sun_dir_enu = sun(150.0, 45.0);
    s.sun_intensity = 2.2;
    s.sun_color = {1.0, 0.96, 0.88};
    s.ambient = 0.45;
    s.sky_zenith = {0.22, 0.42, 0.85};
    s.sky_horizon = {0.70, 0.80, 0.92};
    s.fog_density = 0.0015;
    s.fog_color = {0.75, 0.80, 0.90};
    s.exposure = 0.9;
    s.noise_sigma = 1.5;
    v.push_back(s);
  }
  // CARLA's closed-loop weathers (paper Table II): the camera of samples/carla (320x160)
  // with CARLA's default 90 degree field of view.
  const CameraModel carla = camera_from_fov(320, 160, 90.0);
  const CameraMount carla_mount{2.0, 0.0, 1.4, 0.0};
  {
    Style s;
    s.name = "ClearNoon";
    s.camera = carla;
    s.mount = carla_mount;
    s.sun_dir_enu = sun(180.0, 75.0);
    s.sun_intensity = 2.5;
    s.sun_color = {1.0, 0.98, 0.94};
    s.ambient = 0.5;
    s.sky_zenith = {0.15, 0.35, 0.80};
    s.sky_horizon = {0.60, 0.75, 0.95};
    s.fog_density = 0.0005;
    s.fog_color = {0.70, 0.78, 0.92};
    s.exposure = 0.85;
    v.push_back(s);
  }
  {
    Style s;
    s.name = "WetCloudySunset";
    s.camera = carla;
    s.mount = carla_mount;
    s.sun_dir_enu = sun(270.0, 7.0);
    s.sun_intensity = 0.7;
    s.sun_color = {1.0, 0.58, 0.32};
    s.ambient = 0.55;
    s.sky_zenith = {0.33, 0.36, 0.48};
    s.sky_horizon = {0.92, 0.62, 0.45};
    s.fog_density = 0.002;
    s.fog_color = {0.72, 0.56, 0.50};
    s.wet = 0.8;
    s.exposure = 1.2;
    v.push_back(s);
  }
  {
    Style s;
    s.name = "HardRainSunset";
    s.camera = carla;
    s.mount = carla_mount;
    s.sun_dir_enu = sun(270.0, 7.0);
    s.sun_intensity = 0.2;
    s.sun_color = {1.0, 0.6, 0.4};
    s.ambient = 0.5;
    s.sky_zenith = {0.30, 0.31, 0.35};
    s.sky_horizon = {0.58, 0.50, 0.46};
    s.fog_density = 0.012;
    s.fog_color = {0.50, 0.48, 0.47};
    s.rain = 1.0;
    s.wet = 1.0;
    s.exposure = 1.3;
    v.push_back(s);
  }
  {
    Style s;
    s.name = "HeavyFogMorning";
    s.camera = carla;
    s.mount = carla_mount;
    s.sun_dir_enu = sun(100.0, 15.0);
    s.sun_intensity = 0.3;
    s.sun_color = {1.0, 0.9, 0.8};
    s.ambient = 0.8;
    s.sky_zenith = {0.70, 0.72, 0.75};
    s.sky_horizon = {0.80, 0.80, 0.82};
    s.fog_density = 0.04;
    s.fog_color = {0.78, 0.78, 0.80};
    s.wet = 0.3;
    s.exposure = 1.0;
    v.push_back(s);
  }
  for (auto& s : v) s.sun_dir_enu.normalize();
  return v;
}

const std::vector<Style>& styles() {
  static const std::vector<Style> v = make_styles();
  return v;
}

}  // namespace

std::vector<std::string> style_names() {
  std::vector<std::string> names;
  for (const auto& s : styles()) names.push_back(s.name);
  return names;
}

const Style& style(std::string_view name) {
  for (const auto& s : styles())
    if (s.name == name) return s;
  std::string list;
  for (const auto& s : styles()) list += (list.empty() ? "" : ", ") + s.name;
  throw UsageError("unknown style '" + std::string(name) + "' (styles: " + list + ")");
}

CameraModel scaled(const CameraModel& c, double factor) {
  if (!(factor > 0) || c.width <= 0 || c.height <= 0)
    throw UsageError("camera scale must be positive (got " + std::to_string(factor) + ")");
  return c.resized(std::max(1, static_cast<int>(std::lround(c.width * factor))),
                   std::max(1, static_cast<int>(std::lround(c.height * factor))));
}

// CARLA cameras are defined by their horizontal field of view: fx = fy = w / (2 tan(fov/2)),
// principal point at the image centre.
CameraModel camera_from_fov(int width, int height, double horizontal_fov_deg) {
  if (width <= 0 || height <= 0 || !(horizontal_fov_deg > 0) || !(horizontal_fov_deg < 180))
    throw UsageError("camera: size must be positive and the field of view in (0, 180) degrees");
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = width / (2.0 * std::tan(horizontal_fov_deg * std::numbers::pi / 360.0));
  c.cx = width / 2.0 - 0.5;
  c.cy = height / 2.0 - 0.5;
  return c;
}

}  // namespace dgkit::synth
