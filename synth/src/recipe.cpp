#include "dgkit/synth/recipe.hpp"

#include <cmath>

#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/map/areas.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/synth/traffic_parts.hpp"

namespace fs = std::filesystem;

namespace dgkit::synth {

namespace {

std::string geo_text(const GeoPoint& g) { return text::format_double(g.lat) + "," + text::format_double(g.lon); }

std::string check_geo(const char* field, const std::optional<GeoPoint>& g) {
  if (g && (!(std::abs(g->lat) <= 90) || !(std::abs(g->lon) <= 180)))
    return std::string(field) + " = " + geo_text(*g) + ": latitude/longitude out of range";
  return {};
}

std::int64_t start_time_ns(const std::string& start) {
  std::int64_t ns = -1;
  if (!start.empty() && !text::parse_datetime_ns(start + (start.find('.') == std::string::npos ? ".0" : ""), ns))
    throw OptionError("start", "'" + start + "'", "expected 'YYYY-MM-DD HH:MM:SS[.fraction]'");
  return ns;
}

DriveOptions drive_options(const GenerateRequest& r, RawFormat format, double rate, const LocalFrame& frame) {
  DriveOptions d;
  d.seed = r.seed;
  d.duration_s = static_cast<double>(r.frames - 1) / rate + 0.1;
  d.drive_left = r.drive_left.value_or(format == RawFormat::kRobotCar);
  d.lateral_noise_m = r.lateral_noise_m;
  d.stop_probability = r.stop_probability;
  d.vehicle.cruise_speed = r.speed;
  d.start_speed = r.start_speed;
  d.traffic.light_probability = r.traffic_lights;
  d.traffic.lead_per_km = r.lead_per_km;
  d.traffic.oncoming_per_km = r.oncoming_per_km;
  d.traffic.green_s = r.green_s;
  d.traffic.amber_s = r.amber_s;
  d.traffic.red_s = r.red_s;
  d.traffic.record_hz = rate;  // the traffic's states at the camera frames
  const auto at = [&frame](const GeoPoint& g) {
    const auto p = frame.forward(g);
    return map::Vec2{p.x(), p.y()};
  };
  if (r.route_from) d.from = at(*r.route_from);
  if (r.route_to) d.to = at(*r.route_to);
  throw_if_invalid(d.check());
  return d;
}

LogOptions log_options(const GenerateRequest& r, const Recipe& rc, double rate, const LocalFrame& frame) {
  LogOptions l;
  l.format = rc.format;
  l.frames = r.frames;
  l.rate_hz = rate;
  l.start_ns = start_time_ns(r.start);
  l.name = r.name;
  l.weather = rc.format == RawFormat::kCarla ? rc.look.name : "";  // CARLA's weather: what the camera sees
  l.map_name = rc.env;
  l.frame = frame;
  l.camera = render_camera(rc.style->camera, r.width, r.height, r.scale);
  l.noise.enabled = r.noise;
  l.seed = r.seed;
  if (rc.format == RawFormat::kRobotCar)
    l.robotcar_G_vehicle_ins = convert::read_robotcar_extrinsics(convert::robotcar_default_extrinsics() / "ins.txt");
  // Validated on a stub drive of the right length, before the expensive world is built.
  Drive probe;
  probe.step_s = 1.0 / rc.drive.step_hz;
  probe.states.resize(static_cast<std::size_t>(std::ceil(rc.drive.duration_s * rc.drive.step_hz)) + 1);
  throw_if_invalid(l.check(probe));
  return l;
}

nlohmann::ordered_json recipe_json(const GenerateRequest& r, const Recipe& rc) {
  const CameraModel& c = rc.log.camera;
  const auto opt_geo = [](const std::optional<GeoPoint>& g) { return g ? geo_text(*g) : std::string(); };
  return {
      {"dgkit_version", kVersion},
      {"map_sha256", sha256_file(r.map)},
      {"style", r.style},
      {"format", to_string(rc.format)},
      {"frames", r.frames},
      {"seed", r.seed},
      {"rate_hz", rc.log.rate_hz},
      {"camera", {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}}},
      {"origin", {{"lat", rc.origin.lat}, {"lon", rc.origin.lon}, {"alt", rc.origin.alt}}},
      {"route_from", opt_geo(r.route_from)},
      {"route_to", opt_geo(r.route_to)},
      {"env", rc.env},
      {"name", r.name},
      {"start", r.start},
      {"noise", rc.log.noise.enabled},
      {"drive_left", rc.drive.drive_left},
      {"speed", r.speed},
      {"lateral_noise_m", r.lateral_noise_m},
      {"stop_probability", r.stop_probability},
      {"integration_hz", rc.drive.step_hz}};
}

// The recipe with the appearance, when it is not the style's own, and the start speed, when the
// drive does not start at rest (recipes without either stay as they were written before these
// existed, so their outputs stay up to date).
nlohmann::ordered_json recipe_json_with_look(const GenerateRequest& r, const Recipe& rc) {
  nlohmann::ordered_json j = recipe_json(r, rc);
  if (rc.look.name != r.style) j["appearance"] = rc.look.name;
  if (r.start_speed > 0) j["start_speed"] = r.start_speed;
  if (rc.drive.traffic.any())
    j["traffic"] = {{"lights", r.traffic_lights},
                    {"lead_per_km", r.lead_per_km},
                    {"oncoming_per_km", r.oncoming_per_km},
                    {"light_cycle_s", {r.green_s, r.amber_s, r.red_s}}};
  return j;
}

}  // namespace

std::string GenerateRequest::check() const {
  if (frames < 2 || frames > 1000000) return "frames = " + std::to_string(frames) + ": expected 2..1000000";
  if (!(scale >= 0 && scale <= 4)) return "scale = " + text::format_double(scale) + ": expected a factor in (0, 4]";
  if (!(rate_hz >= 0 && rate_hz <= 400)) return "rate_hz = " + text::format_double(rate_hz) + ": expected (0, 400] Hz";
  if (std::string e = check_geo("route_from", route_from); !e.empty()) return e;
  if (std::string e = check_geo("route_to", route_to); !e.empty()) return e;
  return check_geo("origin", origin);
}

double default_rate(RawFormat f) {
  switch (f) {
    case RawFormat::kKitti: return 10.0;
    case RawFormat::kRobotCar: return 16.0;
    case RawFormat::kCarla: return 20.0;
  }
  return 10.0;
}

// Found in a provisional Mercator frame, whose plane coordinates map back to lat/lon exactly (an
// ENU plane far from the data would lose its height, which the road graph does not keep).
GeoPoint map_centre(const map::MapLoad& map) {
  const LocalFrame f0(FrameKind::kKittiMercator, {0.0, 0.0, 0.0});
  const map::RoadGraph g = map::load_map(map, f0).graph;  // its warnings: generate_log's read says them
  if (g.nodes.empty()) throw DataError(map.map.string(), 0, "the map has no drivable roads (highway=* ways)");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& n : g.nodes) {
    const GeoPoint p = f0.reverse({n.x, n.y, 0.0});
    lo = lo.cwiseMin(Eigen::Vector3d(p.lat, p.lon, 0));
    hi = hi.cwiseMax(Eigen::Vector3d(p.lat, p.lon, 0));
  }
  return {0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0};
}

// CameraIntrinsics::resized: the converters' rule for stored images.
CameraModel render_camera(const CameraModel& c, int width, int height, double scale) {
  int w = c.width, h = c.height;
  if (scale > 0) {
    w = static_cast<int>(std::lround(c.width * scale));
    h = static_cast<int>(std::lround(c.height * scale));
  }
  if (width > 0 && height > 0)
    w = width, h = height;
  else if (width > 0)
    w = width, h = static_cast<int>(std::lround(static_cast<double>(c.height) * width / c.width));
  else if (height > 0)
    h = height, w = static_cast<int>(std::lround(static_cast<double>(c.width) * height / c.height));
  if (w < 2 || h < 2 || w > 8192 || h > 8192)
    throw OptionError("width", std::to_string(w) + "x" + std::to_string(h), "the render size must be 2..8192 pixels");
  return c.resized(w, h);
}

std::string safe_env(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  return out.empty() ? "dgsynth" : out;
}

namespace {

const Style& appearance_style(const std::string& name) {
  try {
    return style(name);
  } catch (const UsageError& e) {
    throw UsageError(std::string("--appearance: ") + e.what());
  }
}

}  // namespace

Style look_of(const Style& drive, const Style& appearance) {
  Style look = appearance;
  look.camera = drive.camera;
  look.mount = drive.mount;
  return look;
}

Recipe make_recipe(const GenerateRequest& r) {
  Recipe rc;
  if (map::is_opendrive_file(r.map))
    throw OptionError("map", r.map.string(), "dgsynth needs an OpenStreetMap file (.osm, .osm.bz2, .pbf)");
  rc.map.map = r.map;
  rc.map.options.strict = r.strict_map;
  rc.map.cache = r.map_cache;
  rc.style = &style(r.style);  // UsageError listing the names
  rc.format = format_for_style(r.style);
  rc.look = look_of(*rc.style, r.appearance.empty() ? *rc.style : appearance_style(r.appearance));
  throw_if_invalid(r.check());
  const double rate = r.rate_hz > 0 ? r.rate_hz : default_rate(rc.format);
  rc.env = safe_env(r.env.empty() ? rc.look.name : r.env);
  rc.origin = r.origin ? *r.origin : map_centre(rc.map);
  const LocalFrame frame(FrameKind::kEnuWgs84, rc.origin);
  rc.drive = drive_options(r, rc.format, rate, frame);
  rc.log = log_options(r, rc, rate, frame);
  rc.json = recipe_json_with_look(r, rc);
  return rc;
}

GenerateSummary generate_log(const Recipe& r, const fs::path& out, bool progress) {
  map::LoadedMap m = map::load_map(r.map, r.log.frame);
  map::Areas areas = map::read_osm_areas(r.map.map, r.log.frame);
  const auto world = World::from_parts(std::move(m.graph), std::move(areas.buildings), std::move(areas.land), {});
  const Drive drive = simulate_drive(world->graph(), r.drive);
  const Style& st = r.look;
  const CameraModel& camera = r.log.camera;
  const std::uint64_t seed = r.log.seed;
  const ImageFn render_image = [&](const VehicleState& s, std::size_t slot, std::uint64_t* rays) {
    const auto pose = camera_pose({s.x, s.y, s.z}, s.yaw, s.pitch, s.roll, st.mount);
    const auto step = static_cast<std::size_t>(std::llround(s.t / drive.step_s));
    const std::vector<Part> parts = traffic_parts(drive.traffic, step / drive.traffic.every, s.t);
    RenderStats stats;
    cv::Mat img = render(*world, pose, camera, st, seed * 1000003ull + slot, parts, {}, &stats);
    *rays += stats.rays;
    return img;
  };
  GenerateSummary sum = generate(drive, r.log, out, render_image, r.json.dump(), progress);
  sum.map_warnings = std::move(m.warnings);
  sum.map_cache_note = std::move(m.cache_note);
  return sum;
}

std::string convert_command(const Recipe& r, const fs::path& out) {
  const nlohmann::json written = nlohmann::json::parse(read_file(out / "synth.json"));
  const std::string input = (out / written.at("inputs").at(0).get<std::string>()).string();
  std::string hint = "dgconvert " + std::string(to_string(r.format)) + " " + input;
  if (r.format == RawFormat::kCarla)
    hint += " --xodr " + (out / (r.env + ".xodr")).string() + " --fps " + text::format_double(r.log.rate_hz);
  hint += " --origin " + text::format_double(r.origin.lat) + "," + text::format_double(r.origin.lon) + "," +
          text::format_double(r.origin.alt) + " -o DATASET";
  return hint;
}

}  // namespace dgkit::synth
