#include "command_generate.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

#include "../common/cli.hpp"
#include "../common/map_cli.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/geodesy.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/synth/recipe.hpp"

namespace fs = std::filesystem;

namespace dgkit::tools::dgsynth {

namespace {

std::optional<GeoPoint> geo_arg(const std::string& flag, const std::string& v) {
  if (v.empty()) return std::nullopt;
  return parse_lat_lon_flag(flag, v);
}

synth::GenerateRequest request(const Args& a) {
  if (a.noise != "on" && a.noise != "off") throw UsageError("--noise: expected on or off, got '" + a.noise + "'");
  if (!a.side.empty() && a.side != "left" && a.side != "right")
    throw UsageError("--drive-side: expected left or right, got '" + a.side + "'");
  synth::GenerateRequest r = a.req;
  r.route_from = geo_arg("--route-from", a.route_from);
  r.route_to = geo_arg("--route-to", a.route_to);
  r.origin = geo_arg("--origin", a.origin);
  r.noise = a.noise == "on";
  if (!a.side.empty()) r.drive_left = a.side == "left";
  const std::vector<double> cycle = parse_numbers("--light-cycle", a.light_cycle, 3);
  r.green_s = cycle[0], r.amber_s = cycle[1], r.red_s = cycle[2];
  return r;
}

void print_summary(const Args& a, const synth::Recipe& rc, const synth::GenerateSummary& sum, const std::string& hint) {
  const std::string format(synth::to_string(rc.format));
  if (a.format == Format::kJson) {
    nlohmann::ordered_json j = {{"output", a.output},
                                {"format", format},
                                {"appearance", rc.look.name},
                                {"up_to_date", sum.up_to_date},
                                {"frames", a.req.frames},
                                {"images_rendered", sum.images_rendered},
                                {"images_reused", sum.images_reused},
                                {"rays", sum.rays},
                                {"seconds", sum.seconds},
                                {"map_warnings", sum.map_warnings},
                                {"map_cache_note", sum.map_cache_note},
                                {"convert", hint},
                                {"provenance", provenance(rc.json)}};
    std::cout << j.dump(2) << "\n";
  } else if (sum.up_to_date) {
    std::cout << "dgsynth: " << a.output << " is up to date (same recipe); nothing to do\nconvert: " << hint << "\n";
  } else {
    const double mrays = sum.seconds > 0 ? static_cast<double>(sum.rays) / sum.seconds * 1e-6 : 0.0;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%lld frames (%lld rendered, %lld reused), %.1f s, %.2f Mrays/s overall",
                  static_cast<long long>(a.req.frames), static_cast<long long>(sum.images_rendered),
                  static_cast<long long>(sum.images_reused), sum.seconds, mrays);
    std::cout << "dgsynth: " << format << " log (" << a.req.style
              << (rc.look.name != a.req.style ? " in the " + rc.look.name + " look" : std::string()) << ", "
              << rc.log.camera.width << "x" << rc.log.camera.height << ") -> " << a.output << ": " << buf
              << "\nconvert: " << hint << "\n";
  }
}

}  // namespace

void add_generate(CLI::App& app, Args& a) {
  auto& r = a.req;
  // Fields checked after parsing (synth::make_recipe) that no single flag below is bound to.
  for (const auto& [field, flag] : {std::pair{"route_from", "--route-from"},
                                    {"route_to", "--route-to"},
                                    {"origin", "--origin"},
                                    {"width", "--width/--height/--scale"},
                                    {"camera", "--width/--height/--scale"},
                                    {"vehicle.cruise_speed", "--speed"},
                                    {"traffic.light_probability", "--traffic-lights"},
                                    {"traffic.lead_per_km", "--lead-vehicles"},
                                    {"traffic.oncoming_per_km", "--oncoming"},
                                    {"traffic.green_s/amber_s/red_s", "--light-cycle"}})
    name_flag(field, flag);
  app.add_option("--map", r.map, "OpenStreetMap file (.osm, .osm.bz2, .pbf): roads, buildings, land use")
      ->required()
      ->check(CLI::ExistingFile);
  add_map_read_options(&app, r.strict_map, r.map_cache);
  std::string styles;
  for (const auto& s : synth::style_names()) styles += (styles.empty() ? "" : ", ") + s;
  app.add_option("--style", r.style,
                 "domain style, which also picks the format: robotcar -> RobotCar run, "
                 "kitti -> KITTI raw drive, any CARLA weather -> CARLA log (" +
                     styles + ")")
      ->required();
  app.add_option("--appearance", r.appearance,
                 "the look of the images, any style's name (light, weather, exposure, sensor noise); the drive, its "
                 "logs, the camera's geometry and the format stay --style's (default: --style's own look)");
  add_field(&app, "--frames", r.frames, "frames", "camera frames to generate (>= 2)")->required();
  app.add_option("--seed", r.seed, "seed of the route, the driving, the sensor noise and the render noise")
      ->capture_default_str();
  app.add_option("-o,--output", a.output, "output folder (written as OUT.dgkit-partial, then renamed)")->required();
  app.add_option("--width", r.width, "render width (default: the style's camera, or --scale)");
  app.add_option("--height", r.height, "render height (default: keeps the camera's aspect)");
  add_field(&app, "--scale", r.scale, "scale", "render at this fraction of the style's camera size (e.g. 0.25)");
  add_field(&app, "--rate", r.rate_hz, "rate_hz",
            "camera rate in Hz, a divisor of 400 (default: kitti 10, robotcar 16, CARLA 20)");
  app.add_option("--route-from", a.route_from, "LAT,LON where the route starts (nearest road node; default: random)");
  app.add_option("--route-to", a.route_to, "LAT,LON of the first goal (default: random)");
  app.add_option("--origin", a.origin,
                 "LAT,LON[,ALT] of the ENU frame of the world and the ground truth "
                 "(default: the centre of the map's roads, altitude 0)");
  app.add_option("--env", r.env,
                 "environment label recorded in synth.json (CARLA: also the recorder's map name, "
                 "which dgconvert uses as the env); default: the style");
  add_field(&app, "--name", r.name, "name",
            "sequence folder: KITTI drive number (0001), RobotCar run folder "
            "(default: the start time), CARLA route folder (default: STYLE_routeSEED)");
  add_field(&app, "--start", r.start, "start",
            "log clock at the first frame, 'YYYY-MM-DD HH:MM:SS[.f]' UTC "
            "(default: kitti 2011-09-26 11:00:00, robotcar 2014-12-09 13:21:02, CARLA 0)");
  app.add_option("--noise", a.noise, "sensor noise of the logs: on (GNSS/INS noise and bias, VO drift) or off")
      ->capture_default_str();
  app.add_option("--drive-side", a.side, "keep left or right (default: left for robotcar, right otherwise)");
  app.add_option("--speed", r.speed, "cruise speed on straight roads, m/s")->capture_default_str();
  name_flag("start_speed", "--start-speed");  // DriveOptions::check
  app.add_option("--start-speed", r.start_speed,
                 "speed at the first frame, m/s (0: from rest; at most the speed profile's there)")
      ->capture_default_str();
  add_field(&app, "--lateral-noise", r.lateral_noise_m, "lateral_noise_m", "lane keeping: std of the lateral offset, m")
      ->capture_default_str();
  add_field(&app, "--stop-probability", r.stop_probability, "stop_probability",
            "chance of a stop at each junction of the route")
      ->capture_default_str();
  app.add_option("--traffic-lights", r.traffic_lights,
                 "share of the route's junctions with a traffic light (0..1); the ego stops on red (scene.csv, "
                 "traffic.csv: the lights' phases)")
      ->capture_default_str();
  app.add_option("--lead-vehicles", r.lead_per_km,
                 "vehicles ahead of the ego on its route, per km; it follows them (IDM) and brakes when they brake")
      ->capture_default_str();
  app.add_option("--oncoming", r.oncoming_per_km, "oncoming vehicles in the other lane of two-way roads, per km")
      ->capture_default_str();
  app.add_option("--light-cycle", a.light_cycle, "GREEN,AMBER,RED: the lights' phase durations (s)")
      ->capture_default_str();
  add_format(&app, a.format, {Format::kText, Format::kJson});
}

int run_generate(const Args& a) {
  const synth::Recipe rc = synth::make_recipe(request(a));
  const synth::GenerateSummary sum = synth::generate_log(rc, a.output, Progress::stderr_is_terminal());
  print_map_warnings("dgsynth", sum.map_warnings, sum.map_cache_note);
  print_summary(a, rc, sum, synth::convert_command(rc, a.output));
  return 0;
}

}  // namespace dgkit::tools::dgsynth
