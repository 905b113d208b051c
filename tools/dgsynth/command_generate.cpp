#include "command_generate.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

#include "../common/cli.hpp"
#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/rasterize/map.hpp"
#include "dgkit/synth/drive.hpp"
#include "dgkit/synth/render.hpp"
#include "dgkit/synth/writers.hpp"

namespace fs = std::filesystem;

namespace dgkit::tools::dgsynth {

namespace {

using synth::RawFormat;

GeoPoint geo_arg(const std::string& flag, const std::string& v) {
  const auto n = parse_numbers(flag, v, 2, 3);
  if (std::abs(n[0]) > 90 || std::abs(n[1]) > 180) throw UsageError(flag + ": latitude/longitude out of range: '" + v + "'");
  return {n[0], n[1], n.size() == 3 ? n[2] : 0.0};
}

// The style's camera at the requested size: focal lengths scale with the size, pixel centres
// keep their place (the rule the converters' pipeline uses for stored images).
synth::CameraModel render_camera(const synth::CameraModel& c, const Args& a) {
  int w = c.width, h = c.height;
  if (a.scale > 0) {
    w = static_cast<int>(std::lround(c.width * a.scale));
    h = static_cast<int>(std::lround(c.height * a.scale));
  }
  if (a.width > 0 && a.height > 0) w = a.width, h = a.height;
  else if (a.width > 0) w = a.width, h = static_cast<int>(std::lround(static_cast<double>(c.height) * a.width / c.width));
  else if (a.height > 0) h = a.height, w = static_cast<int>(std::lround(static_cast<double>(c.width) * a.height / c.height));
  if (w < 2 || h < 2 || w > 8192 || h > 8192)
    throw UsageError("--width/--height/--scale: the render size must be 2..8192 pixels, got " + std::to_string(w) + "x" +
                     std::to_string(h));
  synth::CameraModel r = c;
  const double sx = static_cast<double>(w) / c.width, sy = static_cast<double>(h) / c.height;
  r.width = w;
  r.height = h;
  r.fx *= sx;
  r.fy *= sy;
  r.cx = (c.cx + 0.5) * sx - 0.5;
  r.cy = (c.cy + 0.5) * sy - 0.5;
  return r;
}

// The centre of the map's drivable roads (their bounding box), found in a provisional frame:
// a Mercator one, whose plane coordinates map back to lat/lon exactly (an ENU plane far from
// the data would lose its height, which the road graph does not keep).
GeoPoint map_centre(const fs::path& map) {
  const LocalFrame f0(FrameKind::kKittiMercator, {0.0, 0.0, 0.0});
  const rasterize::RoadGraph g = rasterize::read_osm(map, f0);
  if (g.nodes.empty()) throw DataError(map.string(), 0, "the map has no drivable roads (highway=* ways)");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& n : g.nodes) {
    const GeoPoint p = f0.reverse({n.x, n.y, 0.0});
    lo = lo.cwiseMin(Eigen::Vector3d(p.lat, p.lon, 0));
    hi = hi.cwiseMax(Eigen::Vector3d(p.lat, p.lon, 0));
  }
  return {0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0};
}

std::string safe_env(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  return out.empty() ? "dgsynth" : out;
}

}  // namespace

void add_generate(CLI::App& app, Args& a) {
  app.add_option("--map", a.map, "OpenStreetMap file (.osm, .osm.bz2, .pbf): roads, buildings, land use")
      ->required()->check(CLI::ExistingFile);
  std::string styles;
  for (const auto& s : synth::style_names()) styles += (styles.empty() ? "" : ", ") + s;
  app.add_option("--style", a.style, "domain style, which also picks the format: robotcar -> RobotCar run, "
                                     "kitti -> KITTI raw drive, any CARLA weather -> CARLA log (" + styles + ")")
      ->required();
  app.add_option("--frames", a.frames, "camera frames to generate (>= 2)")->required();
  app.add_option("--seed", a.seed, "seed of the route, the driving, the sensor noise and the render noise")
      ->default_val(1);
  app.add_option("-o,--output", a.output, "output folder (written as OUT.dgkit-partial, then renamed)")->required();
  app.add_option("--width", a.width, "render width (default: the style's camera, or --scale)");
  app.add_option("--height", a.height, "render height (default: keeps the camera's aspect)");
  app.add_option("--scale", a.scale, "render at this fraction of the style's camera size (e.g. 0.25)");
  app.add_option("--rate", a.rate, "camera rate in Hz, a divisor of 400 (default: kitti 10, robotcar 16, CARLA 20)");
  app.add_option("--route-from", a.route_from, "LAT,LON where the route starts (nearest road node; default: random)");
  app.add_option("--route-to", a.route_to, "LAT,LON of the first goal (default: random)");
  app.add_option("--origin", a.origin, "LAT,LON[,ALT] of the ENU frame of the world and the ground truth "
                                       "(default: the centre of the map's roads, altitude 0)");
  app.add_option("--env", a.env, "environment label recorded in synth.json (CARLA: also the recorder's map name, "
                                 "which dgconvert uses as the env); default: the style");
  app.add_option("--name", a.name, "sequence folder: KITTI drive number (0001), RobotCar run folder (default: "
                                   "the start time), CARLA route folder (default: STYLE_routeSEED)");
  app.add_option("--start", a.start, "log clock at the first frame, 'YYYY-MM-DD HH:MM:SS[.f]' UTC (default: "
                                     "kitti 2011-09-26 11:00:00, robotcar 2014-12-09 13:21:02, CARLA 0)");
  app.add_option("--noise", a.noise, "sensor noise of the logs: on (GNSS/INS noise and bias, VO drift) or off")
      ->default_val("on");
  app.add_option("--drive-side", a.side, "keep left or right (default: left for robotcar, right otherwise)");
  app.add_option("--speed", a.speed, "cruise speed on straight roads, m/s")->default_val(10.0);
  app.add_option("--lateral-noise", a.lateral_noise, "lane keeping: std of the lateral offset, m")->default_val(0.15);
  app.add_option("--stop-probability", a.stop_probability, "chance of a stop at each junction of the route")
      ->default_val(0.3);
  app.add_flag("--json", a.json, "print the summary as JSON");
}

int run_generate(const Args& a) {
  const synth::Style& style = synth::style(a.style);  // UsageError listing the names
  const RawFormat format = synth::format_for_style(a.style);
  if (a.noise != "on" && a.noise != "off") throw UsageError("--noise: expected on or off, got '" + a.noise + "'");
  if (!a.side.empty() && a.side != "left" && a.side != "right")
    throw UsageError("--drive-side: expected left or right, got '" + a.side + "'");
  if (a.frames < 2 || a.frames > 1000000) throw UsageError("--frames: expected 2..1000000, got " + std::to_string(a.frames));
  if (a.scale < 0 || a.scale > 4) throw UsageError("--scale: expected a factor in (0, 4], got " + text::format_double(a.scale));
  const double rate = a.rate > 0 ? a.rate : format == RawFormat::kKitti ? 10.0 : format == RawFormat::kRobotCar ? 16.0 : 20.0;
  if (!(rate > 0 && rate <= 400)) throw UsageError("--rate: expected (0, 400] Hz, got " + text::format_double(rate));
  std::int64_t start_ns = -1;
  if (!a.start.empty() && !text::parse_datetime_ns(a.start + (a.start.find('.') == std::string::npos ? ".0" : ""), start_ns))
    throw UsageError("--start: expected 'YYYY-MM-DD HH:MM:SS[.fraction]', got '" + a.start + "'");
  const std::string env = safe_env(a.env.empty() ? a.style : a.env);
  const synth::CameraModel camera = render_camera(style.camera, a);

  const GeoPoint origin = a.origin.empty() ? map_centre(a.map) : geo_arg("--origin", a.origin);
  const LocalFrame frame(FrameKind::kEnuWgs84, origin);

  synth::DriveOptions dopt;
  dopt.seed = a.seed;
  dopt.duration_s = static_cast<double>(a.frames - 1) / rate + 0.1;
  dopt.drive_left = a.side.empty() ? format == RawFormat::kRobotCar : a.side == "left";
  dopt.lateral_noise_m = a.lateral_noise;
  dopt.stop_probability = a.stop_probability;
  dopt.vehicle.cruise_speed = a.speed;
  if (!a.route_from.empty()) {
    const auto p = frame.forward(geo_arg("--route-from", a.route_from));
    dopt.from = rasterize::Vec2{p.x(), p.y()};
  }
  if (!a.route_to.empty()) {
    const auto p = frame.forward(geo_arg("--route-to", a.route_to));
    dopt.to = rasterize::Vec2{p.x(), p.y()};
  }
  if (const std::string e = dopt.check(); !e.empty()) throw UsageError(e);

  synth::LogOptions lopt;
  lopt.format = format;
  lopt.frames = a.frames;
  lopt.rate_hz = rate;
  lopt.start_ns = start_ns;
  lopt.name = a.name;
  lopt.weather = format == RawFormat::kCarla ? a.style : "";
  lopt.map_name = env;
  lopt.frame = frame;
  lopt.camera = camera;
  lopt.noise.enabled = a.noise == "on";
  lopt.seed = a.seed;
  if (format == RawFormat::kRobotCar)
    lopt.robotcar_G_vehicle_ins = convert::read_robotcar_extrinsics(convert::robotcar_default_extrinsics() / "ins.txt");

  // What determines the output: a re-run with the same recipe resumes or does nothing.
  nlohmann::ordered_json recipe = {
      {"dgkit_version", kVersion},
      {"map_sha256", sha256_file(a.map)},
      {"style", a.style},
      {"format", synth::to_string(format)},
      {"frames", a.frames},
      {"seed", a.seed},
      {"rate_hz", rate},
      {"camera", {{"width", camera.width}, {"height", camera.height}, {"fx", camera.fx}, {"fy", camera.fy},
                  {"cx", camera.cx}, {"cy", camera.cy}}},
      {"origin", {{"lat", origin.lat}, {"lon", origin.lon}, {"alt", origin.alt}}},
      {"route_from", a.route_from},
      {"route_to", a.route_to},
      {"env", env},
      {"name", a.name},
      {"start", a.start},
      {"noise", lopt.noise.enabled},
      {"drive_left", dopt.drive_left},
      {"speed", a.speed},
      {"lateral_noise_m", a.lateral_noise},
      {"stop_probability", a.stop_probability},
      {"integration_hz", dopt.step_hz},
  };
  // Validate the log options on a stub drive before the expensive world is built.
  {
    synth::Drive probe;
    probe.step_s = 1.0 / dopt.step_hz;
    probe.states.resize(static_cast<std::size_t>(std::ceil(dopt.duration_s * dopt.step_hz)) + 1);
    if (const std::string e = lopt.check(probe); !e.empty()) throw UsageError(e);
  }

  const auto world = synth::World::from_osm(a.map, frame);
  const synth::Drive drive = synth::simulate_drive(world->graph(), dopt);
  const synth::ImageFn render = [&](const synth::VehicleState& s, std::size_t slot, std::uint64_t* rays) {
    const auto pose = synth::camera_pose({s.x, s.y, s.z}, s.yaw, s.pitch, s.roll, style.mount);
    synth::RenderStats st;
    cv::Mat img = synth::render(*world, pose, camera, style, a.seed * 1000003ull + slot, &st);
    *rays += st.rays;
    return img;
  };
  const synth::GenerateSummary sum =
      synth::generate(drive, lopt, a.output, render, recipe.dump(), Progress::stderr_is_terminal());

  // Which dgconvert call reads it (the inputs are listed in synth.json too).
  const fs::path out(a.output);
  const nlohmann::json written = nlohmann::json::parse(read_file(out / "synth.json"));
  const std::string input = (out / written.at("inputs").at(0).get<std::string>()).string();
  const std::string origin_arg = text::format_double(origin.lat) + "," + text::format_double(origin.lon) + "," +
                                 text::format_double(origin.alt);
  std::string hint = "dgconvert " + std::string(synth::to_string(format)) + " " + input;
  if (format == RawFormat::kCarla)
    hint += " --xodr " + (out / (env + ".xodr")).string() + " --fps " + text::format_double(rate);
  hint += " --origin " + origin_arg + " -o DATASET";
  const double mrays = sum.seconds > 0 ? static_cast<double>(sum.rays) / sum.seconds * 1e-6 : 0.0;
  if (a.json) {
    nlohmann::ordered_json j = {{"output", a.output},
                                {"format", synth::to_string(format)},
                                {"up_to_date", sum.up_to_date},
                                {"frames", a.frames},
                                {"images_rendered", sum.images_rendered},
                                {"images_reused", sum.images_reused},
                                {"rays", sum.rays},
                                {"seconds", sum.seconds},
                                {"convert", hint},
                                {"provenance", provenance(recipe)}};
    std::cout << j.dump(2) << "\n";
  } else if (sum.up_to_date) {
    std::cout << "dgsynth: " << a.output << " is up to date (same recipe); nothing to do\nconvert: " << hint << "\n";
  } else {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%lld frames (%lld rendered, %lld reused), %.1f s, %.2f Mrays/s overall",
                  static_cast<long long>(a.frames), static_cast<long long>(sum.images_rendered),
                  static_cast<long long>(sum.images_reused), sum.seconds, mrays);
    std::cout << "dgsynth: " << synth::to_string(format) << " log (" << a.style << ", " << camera.width << "x"
              << camera.height << ") -> " << a.output << ": " << buf << "\nconvert: " << hint << "\n";
  }
  return 0;
}

}  // namespace dgkit::tools::dgsynth
