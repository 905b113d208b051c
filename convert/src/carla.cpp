// The CARLA reader (docs/source-carla.md): measurement folders (measurements/NNNN.json[.gz] and
// rgb/) and recorder logs (their packets are read in carla_recorder.cpp), poses in the ENU frame
// of the georeference.
#include "dgkit/convert/carla.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/georeference.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/convert/map_pose.hpp"
#include "json_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Matrix3d kS = Eigen::Vector3d(1, -1, 1).asDiagonal();

double number_key(const json& j, const char* key, const std::string& file, double missing = 0.0) {
  const auto it = j.find(key);
  if (it == j.end()) return missing;  // CARLA 0.8 writers omit zero values
  if (!it->is_number() || !std::isfinite(it->get<double>()))
    throw DataError(
        file, 0,
        std::string("key '") + key + "': expected a finite number, got " + (it->is_null() ? "NaN/null" : it->dump()));
  return it->get<double>();
}

std::optional<std::int64_t> number_stem(const fs::path& p) {
  std::string stem = p.filename().string();
  stem = stem.substr(0, stem.find('.'));
  std::int64_t v;
  if (stem.empty() || !text::parse_int64(stem, v) || v < 0) return std::nullopt;
  return v;
}

}  // namespace

Eigen::Vector3d enu_from_carla(const Eigen::Vector3d& p) { return {p.x(), -p.y(), p.z()}; }

Eigen::Quaterniond enu_from_carla_rpy_deg(double roll, double pitch, double yaw) {
  return quat_from_rpy(roll * kDeg, -pitch * kDeg, -yaw * kDeg);
}

Eigen::Quaterniond enu_from_carla_matrix(const Eigen::Matrix3d& R) {
  return Eigen::Quaterniond(kS * R * kS).normalized();
}

CarlaEnuPose enu_from_carla_transform(const Eigen::Matrix4d& world_from_body) {
  return {enu_from_carla(world_from_body.topRightCorner<3, 1>()),
          enu_from_carla_matrix(world_from_body.topLeftCorner<3, 3>())};
}

CarlaEnuPose enu_from_carla_compass(const Eigen::Vector3d& p_carla, double compass) {
  return {enu_from_carla(p_carla), quat_from_rpy(0.0, 0.0, std::numbers::pi / 2 - compass)};
}

GeoPoint read_xodr_georeference(const fs::path& xodr) {
  const auto ref = read_opendrive_georeference(xodr);
  if (!ref) throw DataError(xodr.string(), 0, "no <geoReference> element");
  return GeoReference(*ref, xodr.string()).to_wgs84(0.0, 0.0);
}

std::string CarlaOptions::check() const {
  if (!(fps > 0) || !std::isfinite(fps))
    return "fps = " + text::format_double(fps) + ": expected a positive frame rate";
  if (!(std::abs(georef.lat) <= 90) || !(std::abs(georef.lon) <= 180) || !std::isfinite(georef.alt))
    return "georef = " + text::format_double(georef.lat) + "," + text::format_double(georef.lon) + "," +
           text::format_double(georef.alt) + ": latitude/longitude out of range";
  return {};
}

ReaderInfo CarlaReader::info() const {
  return {"carla", "CARLA measurement folders (measurements/NNNN.json[.gz] + rgb/) and recorder .log files",
          "docs/source-carla.md"};
}

SourceSequence CarlaReader::read(const fs::path& input) const {
  throw_if_invalid(opts_.check());
  std::error_code ec;
  fs::path p = input;
  if (p.filename().empty()) p = p.parent_path();
  if (fs::is_regular_file(p, ec)) return read_recorder(p);
  if (fs::is_directory(p, ec)) return read_measurements(p);
  throw DataError(p.string(), 0, "CARLA input not found (a measurement folder or a recorder .log)");
}

namespace {

// The measurement files of measurements/ (NNNN.json or .json.gz) by frame number; DataError for a
// name that is not a number, a number given twice, or none.
std::vector<std::pair<std::int64_t, fs::path>> list_measurements(const fs::path& mdir) {
  std::vector<std::pair<std::int64_t, fs::path>> files;
  for (const auto& e : fs::directory_iterator(mdir)) {
    const std::string n = e.path().filename().string();
    if (!n.ends_with(".json.gz") && !n.ends_with(".json")) continue;
    const auto num = number_stem(e.path());
    if (!num) throw DataError(e.path().string(), 0, "measurement file name is not a frame number");
    files.emplace_back(*num, e.path());
  }
  std::sort(files.begin(), files.end());
  for (std::size_t i = 1; i < files.size(); ++i)
    if (files[i].first == files[i - 1].first)
      throw DataError(files[i].second.string(), 0, "frame " + std::to_string(files[i].first) + " given twice");
  if (files.empty()) throw DataError(mdir.string(), 0, "no measurements/NNNN.json or .json.gz files");
  return files;
}

// One measurement file as a JSON object (gzip or not; NaN/Infinity read as null).
json read_measurement(const fs::path& f) {
  json j = detail::read_json_file(f);
  if (!j.is_object()) throw DataError(f.string(), 0, "expected a JSON object");
  return j;
}

// The ego pose of a measurement in ENU: from "ego_matrix" (carla_garage), else from "pos_global"
// or "x"/"y", "z" and the compass "theta" (rad, 0 = north, clockwise).
CarlaEnuPose measurement_pose(const json& j, const std::string& fname) {
  if (const auto it = j.find("ego_matrix"); it != j.end()) {
    Eigen::MatrixXd M;
    if (!detail::json_matrix(*it, M, 4, 4))
      throw DataError(fname, 0, "key 'ego_matrix': expected a 4x4 array of finite numbers");
    if (!detail::is_rotation(M.topLeftCorner<3, 3>()))
      throw DataError(fname, 0, "key 'ego_matrix': the upper-left 3x3 is not a rotation");
    return enu_from_carla_transform(M);
  }
  double x, y;
  if (const auto pg = j.find("pos_global"); pg != j.end()) {
    if (!pg->is_array() || pg->size() < 2 || !detail::finite_number((*pg)[0], x) || !detail::finite_number((*pg)[1], y))
      throw DataError(fname, 0, "key 'pos_global': expected [x, y] finite numbers");
  } else {
    x = number_key(j, "x", fname);
    y = number_key(j, "y", fname);
  }
  return enu_from_carla_compass({x, y, number_key(j, "z", fname)}, number_key(j, "theta", fname));
}

}  // namespace

SourceSequence CarlaReader::read_measurements(const fs::path& dir) const {
  std::error_code ec;
  SourceSequence seq;
  seq.name = dir.filename().string();
  seq.env = opts_.env.empty() ? "carla" : opts_.env;
  seq.source = dir.string();
  seq.origin_hint = opts_.georef;
  if (!text::is_safe_name(seq.name))
    throw DataError(dir.string(), 0, "folder name is not usable as a sequence name ([A-Za-z0-9_.+-])");
  const fs::path mdir = dir / "measurements", rgb = dir / "rgb";
  if (!fs::is_directory(mdir, ec))
    throw DataError(mdir.string(), 0, "missing folder (expected measurements/NNNN.json)");
  const auto files = list_measurements(mdir);
  const LocalFrame map(FrameKind::kEnuWgs84, opts_.georef);
  seq.image_root = fs::absolute(rgb);
  for (const auto& [num, f] : files) {
    const json j = read_measurement(f);
    const std::int64_t t_ns = std::llround(static_cast<double>(num) * 1e9 / opts_.fps);
    const CarlaEnuPose pose = measurement_pose(j, f.string());
    const double speed = number_key(j, "speed", f.string());
    const Eigen::Vector3d v = speed * (pose.q * Eigen::Vector3d::UnitX());
    seq.poses.push_back(pose_in_map(map, t_ns, pose.p, pose.q, v, num));
    // Image beside it: rgb/NNNN.png or .jpg, same digits as the measurement.
    const std::string stem = f.filename().string().substr(0, f.filename().string().find('.'));
    fs::path img = rgb / (stem + ".png");
    if (!fs::exists(img, ec)) img = rgb / (stem + ".jpg");
    if (fs::exists(img, ec))
      seq.images.push_back({t_ns, img, num});
    else
      seq.qa.push_back({seq.name, "missing_image", num, (rgb / (stem + ".png|jpg")).string()});
  }
  return seq;
}

SourceSequence CarlaReader::read_recorder(const fs::path& logf) const {
  std::error_code ec;
  if (opts_.image_dir.empty())
    throw OptionError(
        "image_dir: the recorder holds no images: give the folder of its frame-numbered images "
        "(NNNN.png|jpg) for '" +
        logf.string() + "'");
  if (!fs::is_directory(opts_.image_dir, ec))
    throw DataError(opts_.image_dir.string(), 0, "image_dir: folder not found");
  const RecorderLog log = read_carla_recorder(logf);
  SourceSequence seq;
  seq.name = logf.stem().string();
  seq.source = logf.string();
  seq.origin_hint = opts_.georef;
  std::string town = log.map.substr(log.map.find_last_of('/') + 1);
  seq.env = !opts_.env.empty() ? opts_.env : text::is_safe_name(town) ? town : "carla";
  if (!text::is_safe_name(seq.name))
    throw DataError(logf.string(), 0, "file name is not usable as a sequence name ([A-Za-z0-9_.+-])");
  for (const auto& [id, n] : log.unknown_packets)
    seq.qa.push_back({seq.name, "unknown_packet", id,
                      std::to_string(n) + " packet(s) with unknown id " + std::to_string(id) + " skipped by size"});
  if (log.frames.empty()) throw DataError(logf.string(), 0, "no Position packets for the hero");
  const LocalFrame map(FrameKind::kEnuWgs84, opts_.georef);
  std::vector<Eigen::Vector3d> p;
  for (const auto& f : log.frames) p.push_back(enu_from_carla(f.location_m));
  for (std::size_t i = 0; i < log.frames.size(); ++i) {
    const RecorderFrame& f = log.frames[i];
    // The recorder stores no velocity: central differences of the positions.
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == log.frames.size() ? i : i + 1;
    const double dt = log.frames[b].elapsed_s - log.frames[a].elapsed_s;
    const Eigen::Vector3d v = dt > 0 ? Eigen::Vector3d((p[b] - p[a]) / dt) : Eigen::Vector3d::Zero();
    const Eigen::Quaterniond q = enu_from_carla_rpy_deg(f.rotation_deg.x(), f.rotation_deg.y(), f.rotation_deg.z());
    seq.poses.push_back(
        pose_in_map(map, std::llround(f.elapsed_s * 1e9), p[i], q, v, static_cast<std::int64_t>(f.frame)));
  }
  seq.image_root = fs::absolute(opts_.image_dir);
  std::vector<std::pair<std::int64_t, fs::path>> imgs;
  for (const auto& e : fs::directory_iterator(opts_.image_dir)) {
    const auto ext = e.path().extension();
    if (ext != ".png" && ext != ".jpg") continue;
    if (const auto n = number_stem(e.path())) imgs.emplace_back(*n, e.path());
  }
  std::sort(imgs.begin(), imgs.end());
  for (const auto& [n, f] : imgs) {
    const auto it = std::lower_bound(log.frames.begin(), log.frames.end(), static_cast<std::uint64_t>(n),
                                     [](const RecorderFrame& fr, std::uint64_t v) { return fr.frame < v; });
    if (it == log.frames.end() || it->frame != static_cast<std::uint64_t>(n)) {
      seq.qa.push_back({seq.name, "unmatched_image", n,
                        f.string() + ": no hero pose at recorder frame " + std::to_string(n) + "; not used"});
      continue;
    }
    seq.images.push_back({std::llround(it->elapsed_s * 1e9), f, n});
  }
  return seq;
}

}  // namespace dgkit::convert
