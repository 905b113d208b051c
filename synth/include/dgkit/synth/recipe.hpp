#pragma once
// The whole dgsynth generation, callable without the command line: the request (what the flags
// give), its recipe (every resolved setting and the JSON that decides whether a re-run resumes),
// and the run that renders and writes the log (docs/dgsynth.md).
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "dgkit/core/geodesy.hpp"
#include "dgkit/map/load.hpp"
#include "dgkit/synth/drive.hpp"
#include "dgkit/synth/render.hpp"
#include "dgkit/synth/writers.hpp"

namespace dgkit::synth {

// What a user asks for. Zero or empty fields take the style's or the format's default.
struct GenerateRequest {
  std::filesystem::path map;  // OpenStreetMap file
  std::string style;          // also picks the format (format_for_style)
  // The look of the images (light, sky, fog, rain, wet road, exposure, sensor noise): any style's;
  // "" = the style's own. The drive, its logs and the camera's geometry stay the style's.
  std::string appearance;
  std::int64_t frames = 0;  // camera frames, 2..1000000
  std::uint64_t seed = 1;
  int width = 0, height = 0;                     // render size; 0: from scale / the style's camera
  double scale = 0.0;                            // fraction of the style's camera size; 0: native
  double rate_hz = 0.0;                          // camera rate; 0: default_rate(format)
  std::optional<GeoPoint> route_from, route_to;  // nearest road nodes; default random
  std::optional<GeoPoint> origin;                // ENU origin; default map_centre(map)
  std::string env;                               // environment label; default the style (made safe)
  std::string name;                              // sequence folder (LogOptions::name)
  std::string start;                             // 'YYYY-MM-DD HH:MM:SS[.f]' UTC; empty: the format's default
  bool noise = true;                             // sensor noise of the logs
  std::optional<bool> drive_left;                // default: left for RobotCar, right otherwise
  double speed = 10.0;                           // cruise speed, m/s
  double start_speed = 0.0;                      // m/s at the first frame (0: from rest)
  double lateral_noise_m = 0.15;
  double stop_probability = 0.3;
  // Traffic (traffic.hpp): a light at this share of the route's junctions, lead vehicles ahead
  // and oncoming vehicles per km of route; 0: none. The light cycle: green, amber, red (s).
  double traffic_lights = 0.0;
  double lead_per_km = 0.0;
  double oncoming_per_km = 0.0;
  double green_s = 12.0, amber_s = 3.0, red_s = 12.0;
  bool strict_map = false;         // a drivable way referencing a node not in the map is a DataError
  std::string map_cache = "none";  // road graph cache (map::MapLoad::cache): none, auto or a file
  std::string check() const;       // "" when valid, else "field = value: rule"
};

// Everything generate_log needs, resolved from a request.
struct Recipe {
  map::MapLoad map;  // the file, strict_map and map_cache (not part of json: they do not change the log)
  const Style* style = nullptr;
  // What the renderer draws with: the appearance's look on the style's camera and mount.
  Style look;
  RawFormat format = RawFormat::kKitti;
  GeoPoint origin;
  std::string env;
  DriveOptions drive;
  LogOptions log;
  nlohmann::ordered_json json;  // what determines the output (synth.json's recipe)
};

// Camera rate of each format when none is asked for: KITTI 10 Hz, RobotCar 16 Hz, CARLA 20 Hz.
double default_rate(RawFormat f);
// The centre of the bounding box of the map's drivable roads, altitude 0 (read as map says).
GeoPoint map_centre(const map::MapLoad& map);
// The style's camera at the asked size (scale, then width and/or height keeping the aspect);
// OptionError unless 2..8192 px.
CameraModel render_camera(const CameraModel& c, int width, int height, double scale);
// An environment label from any text: characters outside [A-Za-z0-9_.-] become '_'.
std::string safe_env(const std::string& s);
// The appearance's look on the camera and mount of the drive's style (the images change, the
// geometry the raw format's calibration describes does not).
Style look_of(const Style& drive, const Style& appearance);

// Validates the request (OptionError naming the field), reads the map's centre when needed.
Recipe make_recipe(const GenerateRequest& r);

// Simulates the drive, renders and writes the log into out (synth::generate: resumable).
GenerateSummary generate_log(const Recipe& r, const std::filesystem::path& out, bool progress);

// The dgconvert command that reads the written log.
std::string convert_command(const Recipe& r, const std::filesystem::path& out);

}  // namespace dgkit::synth
