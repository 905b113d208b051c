// The nuScenes reader (docs/source-nuscenes.md): the tables of DATAROOT/VERSION, one sequence per
// scene along its camera's sample_data chain, each image with its own ego pose, in the ENU frame
// of the location's map origin.
#include "dgkit/convert/nuscenes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <unordered_map>
#include <unordered_set>

#include "dgkit/convert/map_pose.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "json_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dgkit::convert {

namespace {

// nutonomy/nuscenes-devkit python-sdk/nuscenes/scripts/export_poses.py, REFERENCE_COORDINATES.
struct MapOrigin {
  std::string_view location;
  double lat, lon;
};
constexpr std::array<MapOrigin, 4> kMapOrigins{{{"boston-seaport", 42.336849169438615, -71.05785369873047},
                                                {"singapore-onenorth", 1.2882100868743724, 103.78475189208984},
                                                {"singapore-hollandvillage", 1.2993652317780957, 103.78217697143555},
                                                {"singapore-queenstown", 1.2782562240223188, 103.76741409301758}}};

// One table: its rows (a JSON array of objects) and the row of each token.
struct Table {
  fs::path file;
  json rows;
  std::unordered_map<std::string, std::size_t> by_token;

  const json& operator[](std::size_t i) const { return rows[i]; }
  // "file 'F': record N (token 'T'): " is what a message about row i starts with (DataError).
  std::string at(std::size_t i) const {
    const auto t = rows[i].find("token");
    return "record " + std::to_string(i) +
           (t != rows[i].end() && t->is_string() ? " (token '" + t->get<std::string>() + "')" : "") + ": ";
  }
  [[noreturn]] void fail(std::size_t i, const std::string& key, const std::string& what) const {
    throw DataError(file.string(), 0, at(i) + "key '" + key + "': " + what);
  }
};

Table load_table(const fs::path& dir, const char* name) {
  Table t;
  t.file = dir / (std::string(name) + ".json");
  std::error_code ec;
  if (!fs::is_regular_file(t.file, ec))
    throw DataError(t.file.string(), 0,
                    std::string("missing table '") + name + "' (expected DATAROOT/VERSION/" + name + ".json)");
  t.rows = detail::read_json_file(t.file);
  if (!t.rows.is_array()) throw DataError(t.file.string(), 0, "expected a JSON array of records");
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const json& r = t.rows[i];
    if (!r.is_object()) throw DataError(t.file.string(), 0, "record " + std::to_string(i) + ": expected a JSON object");
    const auto tok = r.find("token");
    if (tok == r.end() || !tok->is_string()) t.fail(i, "token", "expected a string");
    if (!t.by_token.emplace(tok->get<std::string>(), i).second) t.fail(i, "token", "given twice");
  }
  return t;
}

const std::string& str(const Table& t, std::size_t i, const char* key) {
  const auto it = t[i].find(key);
  if (it == t[i].end() || !it->is_string())
    t.fail(i, key, it == t[i].end() ? "missing (expected a string)" : "expected a string, got " + it->dump());
  return it->get_ref<const std::string&>();
}

// An integer in [lo, hi] (sizes, microsecond timestamps that must survive x 1000).
std::int64_t integer(const Table& t, std::size_t i, const char* key, std::int64_t lo = 0,
                     std::int64_t hi = 9'000'000'000'000'000) {
  const auto it = t[i].find(key);
  if (it == t[i].end() || !it->is_number_integer())
    t.fail(i, key, it == t[i].end() ? "missing (expected an integer)" : "expected an integer, got " + it->dump());
  const std::int64_t v = it->get<std::int64_t>();
  if (v < lo || v > hi)
    t.fail(i, key, std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

Eigen::VectorXd numbers(const Table& t, std::size_t i, const char* key, int n) {
  const auto it = t[i].find(key);
  Eigen::MatrixXd m;
  if (it == t[i].end() || !detail::json_matrix(json::array({*it}), m, 1, n))
    t.fail(i, key,
           "expected " + std::to_string(n) + " finite numbers" +
               (it == t[i].end() ? " (missing)" : ", got " + it->dump()));
  return m.row(0).transpose();
}

// The row of `to` that row i of `from` names in key (a token).
std::size_t ref(const Table& from, std::size_t i, const char* key, const Table& to) {
  const std::string& tok = str(from, i, key);
  const auto it = to.by_token.find(tok);
  if (it == to.by_token.end()) from.fail(i, key, "'" + tok + "' is not a token of " + to.file.filename().string());
  return it->second;
}

struct Tables {
  Table log, sensor, calibrated_sensor, scene, sample, ego_pose, sample_data;
  std::unordered_set<std::size_t> camera_calibs;                     // calibrated_sensor rows of the channel
  std::unordered_map<std::size_t, std::size_t> key_frame_of_sample;  // sample row -> its camera key frame row
};

Tables load_tables(const fs::path& dir, const std::string& channel) {
  Tables t;
  t.log = load_table(dir, "log");
  t.sensor = load_table(dir, "sensor");
  t.calibrated_sensor = load_table(dir, "calibrated_sensor");
  t.scene = load_table(dir, "scene");
  t.sample = load_table(dir, "sample");
  t.ego_pose = load_table(dir, "ego_pose");
  t.sample_data = load_table(dir, "sample_data");
  for (std::size_t i = 0; i < t.calibrated_sensor.rows.size(); ++i)
    if (str(t.sensor, ref(t.calibrated_sensor, i, "sensor_token", t.sensor), "channel") == channel)
      t.camera_calibs.insert(i);
  for (std::size_t i = 0; i < t.sample_data.rows.size(); ++i) {
    if (!t.camera_calibs.count(ref(t.sample_data, i, "calibrated_sensor_token", t.calibrated_sensor))) continue;
    const auto k = t.sample_data[i].find("is_key_frame");
    if (k == t.sample_data[i].end() || !k->is_boolean())
      t.sample_data.fail(i, "is_key_frame", "expected true or false");
    if (k->get<bool>()) t.key_frame_of_sample[ref(t.sample_data, i, "sample_token", t.sample)] = i;
  }
  return t;
}

// The scene's camera sample_data rows in chain order: from the first sample's key frame back
// along prev and on along next until "" (or a record of another scene: a finding).
std::vector<std::size_t> camera_chain(const Tables& t, std::size_t scene, const std::string& name,
                                      std::vector<QaFinding>& qa) {
  const std::size_t first = ref(t.scene, scene, "first_sample_token", t.sample);
  const auto start = t.key_frame_of_sample.find(first);
  if (start == t.key_frame_of_sample.end())
    t.scene.fail(scene, "first_sample_token", "its sample has no key frame of the camera in sample_data.json");
  const auto walk = [&](const char* link, std::vector<std::size_t>& out) {
    std::size_t i = start->second;
    while (!str(t.sample_data, i, link).empty()) {
      const std::size_t n = ref(t.sample_data, i, link, t.sample_data);
      if (out.size() > t.sample_data.rows.size()) t.sample_data.fail(i, link, "the chain loops");
      if (str(t.sample, ref(t.sample_data, n, "sample_token", t.sample), "scene_token") !=
          str(t.scene, scene, "token")) {
        qa.push_back({name, "chain_leaves_scene", static_cast<std::int64_t>(n),
                      t.sample_data.file.string() + ": " + t.sample_data.at(n) + "reached by " + link +
                          " belongs to another scene; the chain ends before it"});
        break;
      }
      out.push_back(i = n);
    }
  };
  std::vector<std::size_t> back, fwd;
  walk("prev", back);
  walk("next", fwd);
  std::vector<std::size_t> chain(back.rbegin(), back.rend());
  chain.push_back(start->second);
  chain.insert(chain.end(), fwd.begin(), fwd.end());
  return chain;
}

// The camera of calibrated_sensor row c for images of w x h pixels (camera_intrinsic; the
// camera -> ego transform recorded in its source).
std::optional<CameraModel> camera_model(const Tables& t, std::size_t c, std::int64_t w, std::int64_t h,
                                        const std::string& name, std::vector<QaFinding>& qa) {
  const Table& cs = t.calibrated_sensor;
  const auto k = cs[c].find("camera_intrinsic");
  Eigen::MatrixXd K;
  if (k == cs[c].end() || (k->is_array() && k->empty())) {
    qa.push_back({name, "missing_calib", static_cast<std::int64_t>(c),
                  cs.file.string() + ": " + cs.at(c) + "no camera_intrinsic: camera is null"});
    return std::nullopt;
  }
  if (!detail::json_matrix(*k, K, 3, 3) || !(K(0, 0) > 0) || !(K(1, 1) > 0))
    cs.fail(c, "camera_intrinsic", "expected a 3x3 array of finite numbers with positive focal lengths");
  const Eigen::VectorXd tr = numbers(cs, c, "translation", 3), q = numbers(cs, c, "rotation", 4);
  CameraModel m;
  m.width = static_cast<int>(w), m.height = static_cast<int>(h);
  m.fx = K(0, 0), m.fy = K(1, 1), m.cx = K(0, 2), m.cy = K(1, 2);
  const auto f = [](double v) { return text::format_double(v); };
  m.source = "nuscenes:calibrated_sensor " + str(cs, c, "token") + " camera_intrinsic; camera->ego translation " +
             f(tr[0]) + "," + f(tr[1]) + "," + f(tr[2]) + " m, rotation (w,x,y,z) " + f(q[0]) + "," + f(q[1]) + "," +
             f(q[2]) + "," + f(q[3]);
  return m;
}

// Central differences of the positions (the tables hold no velocity).
void set_velocities(std::vector<Eigen::Vector3d>& p, std::vector<std::int64_t>& t, std::vector<Eigen::Vector3d>& v) {
  v.assign(p.size(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == p.size() ? i : i + 1;
    const double dt = static_cast<double>(t[b] - t[a]) * 1e-9;
    if (dt > 0) v[i] = (p[b] - p[a]) / dt;
  }
}

SourceSequence read_scene(const Tables& t, std::size_t scene, const fs::path& root, const fs::path& dir,
                          const NuScenesOptions& o) {
  SourceSequence seq;
  seq.name = str(t.scene, scene, "name");
  if (!text::is_safe_name(seq.name)) t.scene.fail(scene, "name", "not usable as a sequence name ([A-Za-z0-9_.+-])");
  seq.source = (dir / seq.name).string();
  const std::size_t log = ref(t.scene, scene, "log_token", t.log);
  const std::string& location = str(t.log, log, "location");
  const auto origin = nuscenes_map_origin(location);
  if (!origin)
    t.log.fail(log, "location",
               "'" + location +
                   "' is not one of the four nuScenes maps (boston-seaport, singapore-onenorth, "
                   "singapore-hollandvillage, singapore-queenstown)");
  seq.env = o.env.empty() ? location : o.env;
  seq.origin_hint = *origin;
  seq.image_root = fs::absolute(root);
  const LocalFrame map(FrameKind::kEnuWgs84, *origin);
  std::vector<Eigen::Vector3d> p, v;
  std::vector<Eigen::Quaterniond> q;
  std::vector<std::int64_t> tp, rec;
  std::optional<std::size_t> calib;
  for (const std::size_t i : camera_chain(t, scene, seq.name, seq.qa)) {
    if (o.key_frames_only && !t.sample_data[i]["is_key_frame"].get<bool>()) continue;
    const std::size_t e = ref(t.sample_data, i, "ego_pose_token", t.ego_pose);
    const std::size_t c = ref(t.sample_data, i, "calibrated_sensor_token", t.calibrated_sensor);
    const std::int64_t ts = integer(t.sample_data, i, "timestamp"), te = integer(t.ego_pose, e, "timestamp");
    if (!calib)
      seq.camera = camera_model(t, *(calib = c), integer(t.sample_data, i, "width", 1, 65536),
                                integer(t.sample_data, i, "height", 1, 65536), seq.name, seq.qa);
    if (c != *calib)
      seq.qa.push_back(
          {seq.name, "calibration_change", static_cast<std::int64_t>(i),
           t.sample_data.file.string() + ": " + t.sample_data.at(i) +
               "another calibrated_sensor than the scene's first image; the first one's camera is stored"});
    if (std::abs(static_cast<double>(ts - te)) * 1e-6 > o.max_pose_time_offset_s)
      seq.qa.push_back({seq.name, "pose_time_offset", static_cast<std::int64_t>(i),
                        t.sample_data.file.string() + ": " + t.sample_data.at(i) + "its ego pose is " +
                            text::format_double(static_cast<double>(te - ts) * 1e-6) + " s from the image"});
    const Eigen::VectorXd tr = numbers(t.ego_pose, e, "translation", 3), qr = numbers(t.ego_pose, e, "rotation", 4);
    if (std::abs(qr.norm() - 1.0) > 1e-3) t.ego_pose.fail(e, "rotation", "not a unit quaternion (w, x, y, z)");
    p.push_back(tr), q.emplace_back(qr[0], qr[1], qr[2], qr[3]), tp.push_back(te * 1000),
        rec.push_back(static_cast<std::int64_t>(i));
    const fs::path img = root / str(t.sample_data, i, "filename");
    std::error_code ec;
    if (fs::exists(img, ec))
      seq.images.push_back({ts * 1000, img, static_cast<std::int64_t>(i)});
    else
      seq.qa.push_back({seq.name, "missing_image", static_cast<std::int64_t>(i), img.string()});
  }
  set_velocities(p, tp, v);
  for (std::size_t k = 0; k < p.size(); ++k)
    seq.poses.push_back(pose_in_map(map, tp[k], p[k], q[k].normalized(), v[k], rec[k]));
  return seq;
}

// One dataset has one ENU frame: its sequences must lie within tens of kilometres of each other.
void check_one_region(const std::vector<SourceSequence>& seqs) {
  const LocalFrame first(FrameKind::kEnuWgs84, *seqs.front().origin_hint);
  for (const SourceSequence& s : seqs)
    if (first.forward(*s.origin_hint).norm() > 50e3)
      throw OptionError("locations", "(any)",
                        "scenes " + seqs.front().name + " and " + s.name +
                            " lie on maps more than 50 km apart, and one dataset has one ENU frame: convert each "
                            "city into its own dataset");
}

}  // namespace

std::optional<GeoPoint> nuscenes_map_origin(std::string_view location) {
  for (const auto& m : kMapOrigins)
    if (m.location == location) return GeoPoint{m.lat, m.lon, 0.0};
  return std::nullopt;
}

std::string NuScenesOptions::check() const {
  if (version.empty() || !text::is_safe_name(version))
    return "version = '" + version + "': expected a folder name such as v1.0-mini";
  if (channel.empty() || !text::is_safe_name(channel))
    return "channel = '" + channel + "': expected a sensor channel such as CAM_FRONT";
  if (!env.empty() && !text::is_safe_name(env)) return "env = '" + env + "': not a valid label ([A-Za-z0-9_.+-])";
  if (!(max_pose_time_offset_s >= 0) || !std::isfinite(max_pose_time_offset_s))
    return "max_pose_time_offset_s = " + text::format_double(max_pose_time_offset_s) +
           ": expected a non-negative number of seconds";
  return {};
}

ReaderInfo NuScenesReader::info() const {
  return {"nuscenes", "nuScenes tables (DATAROOT/VERSION/*.json): the front camera's key frames and sweeps per scene",
          "docs/source-nuscenes.md"};
}

std::vector<SourceSequence> NuScenesReader::read_scenes(const fs::path& dataroot) const {
  throw_if_invalid(opts_.check());
  const fs::path dir = dataroot / opts_.version;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw DataError(dir.string(), 0, "no tables folder DATAROOT/VERSION (version = '" + opts_.version + "')");
  const Tables t = load_tables(dir, opts_.channel);
  if (t.camera_calibs.empty())
    throw DataError(t.sensor.file.string(), 0, "no sensor of channel '" + opts_.channel + "' with a calibrated_sensor");
  std::unordered_map<std::string, std::size_t> by_name;
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < t.scene.rows.size(); ++i) by_name[str(t.scene, i, "name")] = i;
  for (const std::string& n : opts_.scenes) {
    const auto it = by_name.find(n);
    if (it == by_name.end())
      throw UsageError("--scene " + n + ": no scene of that name in " + (dir / "scene.json").string() + " (" +
                       std::to_string(t.scene.rows.size()) + " scenes)");
    chosen.push_back(it->second);
  }
  if (opts_.scenes.empty())
    for (std::size_t i = 0; i < t.scene.rows.size(); ++i) chosen.push_back(i);
  std::vector<SourceSequence> out;
  for (const std::size_t s : chosen) {
    const std::string& loc = str(t.log, ref(t.scene, s, "log_token", t.log), "location");
    if (opts_.locations.empty() || std::count(opts_.locations.begin(), opts_.locations.end(), loc))
      out.push_back(read_scene(t, s, dataroot, dir, opts_));
  }
  if (out.empty()) throw UsageError("no scene of " + (dir / "scene.json").string() + " is at the locations asked for");
  check_one_region(out);
  return out;
}

SourceSequence NuScenesReader::read(const fs::path& dataroot) const {
  if (opts_.scenes.size() != 1)
    throw OptionError("scenes", std::to_string(opts_.scenes.size()) + " names",
                      "read() reads one scene: name exactly one (read_scenes reads several)");
  return std::move(read_scenes(dataroot).front());
}

}  // namespace dgkit::convert
