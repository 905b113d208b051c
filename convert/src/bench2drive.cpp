// The Bench2Drive reader (docs/source-bench2drive.md): one clip folder, anno/NNNNN.json.gz per
// frame (read on every core), camera/rgb_front/NNNNN.jpg beside it; poses by the CARLA rule of
// carla.cpp in the ENU frame of the town's georeference.
#include "dgkit/convert/bench2drive.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <numbers>
#include <regex>

#include "dgkit/convert/carla.hpp"
#include "dgkit/convert/map_pose.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "json_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A number of the annotation (key path for the message); DataError unless finite.
double number_at(const json& j, const char* key, const std::string& file) {
  const auto it = j.find(key);
  double v;
  if (it == j.end()) throw DataError(file, 0, std::string("key '") + key + "': missing (expected a number)");
  if (!detail::finite_number(*it, v))
    throw DataError(
        file, 0,
        std::string("key '") + key + "': expected a finite number, got " + (it->is_null() ? "NaN/null" : it->dump()));
  return v;
}

struct EgoBox {
  Eigen::Matrix4d world_from_ego = Eigen::Matrix4d::Identity();  // CARLA world, metres
  double speed = std::nan("");                                   // forward speed (m/s) if given
};

// The ego_vehicle entry of bounding_boxes, if there is one with a world2ego.
std::optional<EgoBox> ego_box(const json& j, const std::string& file) {
  const auto boxes = j.find("bounding_boxes");
  if (boxes == j.end()) return std::nullopt;
  if (!boxes->is_array()) throw DataError(file, 0, "key 'bounding_boxes': expected an array");
  for (std::size_t i = 0; i < boxes->size(); ++i) {
    const json& b = (*boxes)[i];
    if (!b.is_object() || b.value("class", json()) != "ego_vehicle" || !b.contains("world2ego")) continue;
    const std::string key = "key 'bounding_boxes[" + std::to_string(i) + "].world2ego': ";
    Eigen::MatrixXd m;
    if (!detail::json_matrix(b["world2ego"], m, 4, 4))
      throw DataError(file, 0, key + "expected a 4x4 array of finite numbers");
    if (!detail::is_rotation(m.topLeftCorner<3, 3>()))
      throw DataError(file, 0, key + "the upper-left 3x3 is not a rotation");
    EgoBox e;
    const Eigen::Matrix4d w2e = m;
    e.world_from_ego = w2e.inverse();
    if (const auto s = b.find("speed"); s != b.end()) detail::finite_number(*s, e.speed);
    return e;
  }
  return std::nullopt;
}

struct AnnoFrame {
  std::int64_t num = 0;
  fs::path file;
  CarlaEnuPose pose;
  double speed = 0.0;
  std::vector<QaFinding> qa;
  std::exception_ptr error;
};

// The two headings and positions of a frame agree within the tolerances (else a finding).
void check_against_box(const CarlaEnuPose& anno, const CarlaEnuPose& box, const Bench2DriveOptions& o,
                       const std::string& seq, AnnoFrame& f) {
  const double d_yaw = wrap_angle(heading_of(anno.q) - heading_of(box.q)) / kDeg;
  if (std::abs(d_yaw) > o.heading_tolerance_deg)
    f.qa.push_back({seq, "heading_mismatch", f.num,
                    f.file.string() + ": theta gives yaw " + text::format_double(heading_of(anno.q) / kDeg) +
                        " deg, world2ego " + text::format_double(heading_of(box.q) / kDeg) + " deg (differ by " +
                        text::format_double(std::abs(d_yaw)) + " > " + text::format_double(o.heading_tolerance_deg) +
                        ")"});
  const double d_pos = (anno.p - box.p).head<2>().norm();
  if (d_pos > o.position_tolerance_m)
    f.qa.push_back({seq, "position_mismatch", f.num,
                    f.file.string() + ": x, y are " + text::format_double(d_pos) +
                        " m from world2ego's translation (> " + text::format_double(o.position_tolerance_m) + ")"});
}

// The annotation's own pose (x, y, compass theta; z from the ego box), when theta is finite.
std::optional<CarlaEnuPose> anno_pose(const json& j, const std::optional<EgoBox>& box, const std::string& file) {
  const auto theta = j.find("theta");
  double compass;
  if (theta == j.end() || !detail::finite_number(*theta, compass)) return std::nullopt;
  const double z = box ? box->world_from_ego(2, 3) : 0.0;  // the annotation has no z
  return enu_from_carla_compass({number_at(j, "x", file), number_at(j, "y", file), z}, compass);
}

// The pose of one annotation by the chosen rule, checked against the other one.
CarlaEnuPose frame_pose(const json& j, const std::optional<EgoBox>& box, const Bench2DriveOptions& o,
                        const std::string& seq, AnnoFrame& f) {
  const std::string file = f.file.string();
  std::optional<CarlaEnuPose> from_box;
  if (box) from_box = enu_from_carla_transform(box->world_from_ego);
  if (o.pose == B2dPose::kBox && !from_box)
    throw DataError(file, 0, "pose = box: no bounding_boxes entry of class 'ego_vehicle' with a world2ego");
  const std::optional<CarlaEnuPose> from_anno =
      o.pose == B2dPose::kBox && !j.contains("x") ? std::nullopt : anno_pose(j, box, file);
  if (from_anno && from_box) check_against_box(*from_anno, *from_box, o, seq, f);
  if (o.pose == B2dPose::kBox) return *from_box;
  if (from_anno) return *from_anno;
  const auto theta = j.find("theta");
  if (!from_box || (theta != j.end() && !theta->is_null())) number_at(j, "theta", file);  // throws, naming it
  f.qa.push_back({seq, "nonfinite_theta", f.num, file + ": theta is NaN, null or missing; heading from world2ego"});
  CarlaEnuPose p = enu_from_carla_compass({number_at(j, "x", file), number_at(j, "y", file), 0.0}, 0.0);
  p.p.z() = from_box->p.z();
  p.q = from_box->q;
  return p;
}

// speed (m/s, the speedometer; null when CARLA returned None), else the ego box's.
double frame_speed(const json& j, const std::optional<EgoBox>& box, const std::string& seq, AnnoFrame& f) {
  const auto it = j.find("speed");
  double v;
  if (it != j.end() && detail::finite_number(*it, v)) return v;
  if ((it == j.end() || it->is_null()) && box && std::isfinite(box->speed)) {
    f.qa.push_back({seq, "missing_speed", f.num, f.file.string() + ": speed is null; the ego box's speed used"});
    return box->speed;
  }
  return number_at(j, "speed", f.file.string());  // throws, naming the key
}

AnnoFrame read_frame(std::int64_t num, const fs::path& file, const Bench2DriveOptions& o, const std::string& seq) {
  AnnoFrame f;
  f.num = num;
  f.file = file;
  try {
    const json j = detail::read_json_file(file);
    if (!j.is_object()) throw DataError(file.string(), 0, "expected a JSON object");
    const auto box = ego_box(j, file.string());
    f.pose = frame_pose(j, box, o, seq, f);
    f.speed = frame_speed(j, box, seq, f);
  } catch (...) {
    f.error = std::current_exception();
  }
  return f;
}

// anno/NNNNN.json.gz by frame number; DataError for a name that is not a number, or none.
std::vector<std::pair<std::int64_t, fs::path>> list_annos(const fs::path& dir) {
  std::vector<std::pair<std::int64_t, fs::path>> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (!n.ends_with(".json.gz")) continue;
    std::int64_t v;
    if (!text::parse_int64(n.substr(0, n.size() - 8), v) || v < 0)
      throw DataError(e.path().string(), 0, "annotation file name is not a frame number (NNNNN.json.gz)");
    files.emplace_back(v, e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw DataError(dir.string(), 0, "no NNNNN.json.gz annotation files");
  return files;
}

// The front camera of sensors.CAM_FRONT: intrinsic, image size, fov (checked against the
// intrinsic) and cam2ego (recorded in the model's source).
std::optional<CameraModel> front_camera(const json& j, const std::string& file, const std::string& seq,
                                        std::vector<QaFinding>& qa) {
  const json* cam = nullptr;
  if (const auto s = j.find("sensors"); s != j.end() && s->is_object())
    if (const auto c = s->find("CAM_FRONT"); c != s->end() && c->is_object()) cam = &*c;
  if (!cam) {
    qa.push_back({seq, "missing_calib", -1, file + ": no sensors.CAM_FRONT: camera is null"});
    return std::nullopt;
  }
  const std::string key = "key 'sensors.CAM_FRONT.";
  Eigen::MatrixXd K, c2e;
  if (!cam->contains("intrinsic") || !detail::json_matrix((*cam)["intrinsic"], K, 3, 3) || !(K(0, 0) > 0) ||
      !(K(1, 1) > 0))
    throw DataError(file, 0, key + "intrinsic': expected a 3x3 array of finite numbers, positive focal lengths");
  CameraModel m;
  const double w = number_at(*cam, "image_size_x", file), h = number_at(*cam, "image_size_y", file);
  if (!(w >= 1 && w <= 65536 && h >= 1 && h <= 65536))
    throw DataError(file, 0, key + "image_size_x/y': expected sizes of 1..65536 pixels");
  m.width = static_cast<int>(w), m.height = static_cast<int>(h);
  m.fx = K(0, 0), m.fy = K(1, 1), m.cx = K(0, 2), m.cy = K(1, 2);
  m.source = "bench2drive:sensors.CAM_FRONT.intrinsic";
  if (cam->contains("cam2ego") && detail::json_matrix((*cam)["cam2ego"], c2e, 4, 4)) {
    const Eigen::Vector3d t = enu_from_carla(c2e.topRightCorner<3, 1>()) + Eigen::Vector3d::Zero();  // no -0
    m.source += "; cam2ego translation " + text::format_double(t.x()) + "," + text::format_double(t.y()) + "," +
                text::format_double(t.z()) + " m (ego x forward, y left, z up)";
  }
  double fov;
  if (const auto f = cam->find("fov"); f != cam->end() && detail::finite_number(*f, fov) && fov > 0 && fov < 180) {
    const double fx_fov = m.width / (2.0 * std::tan(fov * kDeg / 2));
    if (std::abs(fx_fov - m.fx) > 0.01 * m.fx)
      qa.push_back({seq, "camera_mismatch", -1,
                    file + ": fov " + text::format_double(fov) + " deg gives fx " + text::format_double(fx_fov) +
                        ", the intrinsic " + text::format_double(m.fx)});
  }
  return m;
}

std::string env_label(const Bench2DriveOptions& o, const std::optional<B2dClipName>& name, const fs::path& clip) {
  if (!o.env.empty()) return o.env;
  if (!name)
    throw DataError(clip.string(), 0,
                    "folder name is not Scenario_TownNN_RouteN_WeatherN (nor TownNN_weatherN_routeN in a "
                    "scenario folder): give the environment with --env");
  switch (o.env_by) {
    case B2dEnvBy::kTown: return name->town;
    case B2dEnvBy::kScenario: return name->scenario;
    case B2dEnvBy::kWeather: break;
  }
  return name->weather;
}

GeoPoint clip_georef(const Bench2DriveOptions& o, const std::optional<B2dClipName>& name, const fs::path& clip) {
  if (o.xodr_dir.empty()) return o.georef;
  if (!name) throw DataError(clip.string(), 0, "xodr_dir: the folder name names no town (TownNN)");
  const fs::path x = o.xodr_dir / (name->town + ".xodr");
  std::error_code ec;
  if (!fs::is_regular_file(x, ec))
    throw DataError(x.string(), 0, "no OpenDRIVE map of " + name->town + " (TownNN.xodr in the folder of town maps)");
  return read_xodr_georeference(x);
}

}  // namespace

std::optional<B2dClipName> parse_bench2drive_clip(const fs::path& clip_in) {
  fs::path clip = clip_in.filename().empty() ? clip_in.parent_path() : clip_in;
  static const std::regex released("^(.+)_(Town[0-9]+[A-Za-z]*)_([Rr]oute[0-9]+)_([Ww]eather[0-9]+)$");
  static const std::regex nested("^(Town[0-9]+[A-Za-z]*)_([Ww]eather[0-9]+)_([Rr]oute[0-9]+)$");
  const auto cap = [](const std::string& s) {
    return std::string(1, static_cast<char>(std::toupper(s[0]))) + s.substr(1);
  };
  std::smatch m;
  const std::string n = clip.filename().string();
  if (std::regex_match(n, m, released)) return B2dClipName{m[1], m[2], cap(m[3]), cap(m[4])};
  const std::string parent = clip.parent_path().filename().string();
  if (std::regex_match(n, m, nested) && text::is_safe_name(parent))
    return B2dClipName{parent, m[1], cap(m[3]), cap(m[2])};
  return std::nullopt;
}

std::string Bench2DriveOptions::check() const {
  if (!(fps > 0) || !std::isfinite(fps))
    return "fps = " + text::format_double(fps) + ": expected a positive frame rate";
  if (!(heading_tolerance_deg > 0) || !std::isfinite(heading_tolerance_deg))
    return "heading_tolerance_deg = " + text::format_double(heading_tolerance_deg) + ": expected a positive angle";
  if (!(position_tolerance_m > 0) || !std::isfinite(position_tolerance_m))
    return "position_tolerance_m = " + text::format_double(position_tolerance_m) + ": expected a positive distance";
  if (!(std::abs(georef.lat) <= 90) || !(std::abs(georef.lon) <= 180) || !std::isfinite(georef.alt))
    return "georef = " + text::format_double(georef.lat) + "," + text::format_double(georef.lon) + ": out of range";
  if (!env.empty() && !text::is_safe_name(env)) return "env = '" + env + "': not a valid label ([A-Za-z0-9_.+-])";
  return {};
}

ReaderInfo Bench2DriveReader::info() const {
  return {"bench2drive", "Bench2Drive clips (anno/NNNNN.json.gz + camera/rgb_front/NNNNN.jpg, CARLA leaderboard 2)",
          "docs/source-bench2drive.md"};
}

SourceSequence Bench2DriveReader::read(const fs::path& input) const {
  throw_if_invalid(opts_.check());
  std::error_code ec;
  const fs::path clip = input.filename().empty() ? input.parent_path() : input;
  if (!fs::is_directory(clip, ec)) throw DataError(clip.string(), 0, "Bench2Drive clip folder not found");
  SourceSequence seq;
  seq.name = clip.filename().string();
  seq.source = input.string();
  if (!text::is_safe_name(seq.name))
    throw DataError(clip.string(), 0, "folder name is not usable as a sequence name ([A-Za-z0-9_.+-])");
  const auto name = parse_bench2drive_clip(clip);
  seq.env = env_label(opts_, name, clip);
  const GeoPoint georef = clip_georef(opts_, name, clip);
  seq.origin_hint = georef;
  const fs::path anno = clip / "anno", rgb = clip / "camera" / "rgb_front";
  if (!fs::is_directory(anno, ec)) throw DataError(anno.string(), 0, "missing folder (expected anno/NNNNN.json.gz)");
  const auto files = list_annos(anno);
  std::vector<AnnoFrame> frames(files.size());
  tbb::parallel_for(std::size_t{0}, files.size(),
                    [&](std::size_t i) { frames[i] = read_frame(files[i].first, files[i].second, opts_, seq.name); });
  const LocalFrame map(FrameKind::kEnuWgs84, georef);
  seq.image_root = fs::absolute(rgb);
  for (AnnoFrame& f : frames) {
    if (f.error) std::rethrow_exception(f.error);  // the first broken frame, in frame order
    const std::int64_t t_ns = std::llround(static_cast<double>(f.num) * 1e9 / opts_.fps);
    const Eigen::Vector3d v = f.speed * (f.pose.q * Eigen::Vector3d::UnitX());
    seq.poses.push_back(pose_in_map(map, t_ns, f.pose.p, f.pose.q, v, f.num));
    seq.qa.insert(seq.qa.end(), f.qa.begin(), f.qa.end());
    const fs::path img = rgb / (f.file.filename().string().substr(0, f.file.filename().string().size() - 8) + ".jpg");
    if (fs::exists(img, ec))
      seq.images.push_back({t_ns, img, f.num});
    else
      seq.qa.push_back({seq.name, "missing_image", f.num, img.string()});
  }
  seq.camera =
      front_camera(detail::read_json_file(files.front().second), files.front().second.string(), seq.name, seq.qa);
  return seq;
}

}  // namespace dgkit::convert
