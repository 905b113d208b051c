#include "dgkit/convert/robotcar.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>

#include "dgkit/core/data_files.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/convert/pipeline.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert {

namespace {

constexpr const char* kInsColumns[] = {
    "timestamp", "ins_status", "latitude", "longitude", "altitude", "northing", "easting",
    "down", "utm_zone", "velocity_north", "velocity_east", "velocity_down", "roll", "pitch", "yaw"};
constexpr const char* kVoColumns[] = {"source_timestamp", "destination_timestamp", "x", "y", "z",
                                      "roll", "pitch", "yaw"};
constexpr const char* kGoodStatus = "INS_SOLUTION_GOOD";

// SDK axes (x forward, y right, z down) <-> dgkit axes (x forward, y left, z up).
const Eigen::Matrix3d kFlip = Eigen::Vector3d(1, -1, -1).asDiagonal();

struct Camera {
  const char* dir;         // below the run folder
  const char* timestamps;  // file below the run folder
  const char* model;       // SDK model name
  const char* bayer;
  int width, height;
};

const Camera* find_camera(const std::string& name) {
  static const std::map<std::string, Camera, std::less<>> cams = {
      {"stereo/centre", {"stereo/centre", "stereo.timestamps", "stereo_narrow_left", "GBRG", 1280, 960}},
      {"stereo/left", {"stereo/left", "stereo.timestamps", "stereo_wide_left", "GBRG", 1280, 960}},
      {"stereo/right", {"stereo/right", "stereo.timestamps", "stereo_wide_right", "GBRG", 1280, 960}},
      {"mono_left", {"mono_left", "mono_left.timestamps", "mono_left", "RGGB", 1024, 1024}},
      {"mono_right", {"mono_right", "mono_right.timestamps", "mono_right", "RGGB", 1024, 1024}},
      {"mono_rear", {"mono_rear", "mono_rear.timestamps", "mono_rear", "RGGB", 1024, 1024}},
  };
  const auto it = cams.find(name);
  return it == cams.end() ? nullptr : &it->second;
}


// Splits a CSV row and checks its column count against the header.
template <std::size_t N>
std::vector<std::string_view> row_fields(std::string_view line, const char* const (&)[N],
                                         const std::string& file, std::int64_t n,
                                         std::size_t extra = 0) {
  auto f = text::split(line, ',');
  for (auto& x : f) x = text::trim(x);
  if (f.size() != N + extra)
    throw DataError(file, n, "expected " + std::to_string(N + extra) + " comma-separated columns, found " +
                                 std::to_string(f.size()) + (f.size() < N + extra ? " (truncated row?)" : ""));
  return f;
}

template <std::size_t N>
void check_header(std::string_view line, const char* const (&columns)[N], const std::string& file,
                  std::size_t extra_allowed = 0) {
  auto f = text::split(line, ',');
  bool ok = f.size() >= N && f.size() <= N + extra_allowed;
  for (std::size_t i = 0; ok && i < N; ++i) ok = text::trim(f[i]) == columns[i];
  if (!ok) {
    std::string want;
    for (std::size_t i = 0; i < N; ++i) want += (i ? "," : "") + std::string(columns[i]);
    throw DataError(file, 1, "expected the header '" + want + "', got '" + std::string(line) + "'");
  }
}

std::int64_t stamp_field(std::string_view tok, const char* column, const std::string& file,
                         std::int64_t n) {
  std::int64_t v;
  // Integer parse only (some files zero-pad the stamps): never through a float.
  // At most INT64_MAX / 1000: the stamps become nanoseconds (year 2262).
  if (!text::parse_int64(tok, v) || v < 0 || v > INT64_MAX / 1000)
    throw DataError(file, n, std::string("column '") + column +
                                 "': expected UNIX microseconds (a non-negative integer up to " +
                                 std::to_string(INT64_MAX / 1000) + "), got '" + std::string(tok) + "'");
  return v;
}

double number_field(std::string_view tok, const char* column, const std::string& file, std::int64_t n) {
  double v;
  if (!text::parse_double(tok, v) || !std::isfinite(v))
    throw DataError(file, n, std::string("column '") + column + "': expected a finite number, got '" +
                                 std::string(tok) + "'");
  return v;
}

Eigen::Matrix3d rpy_matrix(double roll, double pitch, double yaw) {
  return quat_from_rpy(roll, pitch, yaw).toRotationMatrix();  // Rz(yaw) Ry(pitch) Rx(roll)
}

// A rigid pose in the run's anchor ENU frame, body axes of dgkit.
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Rigid operator*(const Rigid& o) const { return {R * o.R, R * o.p + p}; }
  Rigid inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

// SDK transform (SDK axes) -> the same transform between dgkit body axes.
Rigid to_dgkit_axes(const Eigen::Matrix4d& G) {
  return {kFlip * G.topLeftCorner<3, 3>() * kFlip, kFlip * G.topRightCorner<3, 1>()};
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// INS vehicle poses in the anchor frame, interpolated on demand.
class InsTrack {
 public:
  std::vector<std::int64_t> t;  // ns
  std::vector<PoseSample> s;    // p, q, v in the anchor frame (vehicle origin and axes)
  std::vector<std::int64_t> line;

  bool covers(std::int64_t tn) const { return !t.empty() && tn >= t.front() && tn <= t.back(); }
  PoseSample at(std::int64_t tn) const {
    const auto up = std::upper_bound(t.begin(), t.end(), tn);
    if (up == t.end()) return s.back();
    const std::size_t b = static_cast<std::size_t>(up - t.begin());
    if (b == 0) return s.front();
    const std::size_t a = b - 1;
    if (t[a] == tn) return s[a];
    const double w = static_cast<double>(tn - t[a]) / static_cast<double>(t[b] - t[a]);
    return interpolate(s[a], s[b], w);
  }
};

}  // namespace

Eigen::Quaterniond enu_from_ned_rpy(double roll, double pitch, double yaw) {
  // R_enu_ned * Rz(yaw) Ry(pitch) Rx(roll) * R_frd_flu with R_enu_ned = Rz(pi/2) Rx(pi) and
  // R_frd_flu = Rx(pi); conjugating by Rx(pi) negates the z and y rotations.
  return quat_from_rpy(roll, -pitch, std::numbers::pi / 2 - yaw);
}

bool parse_robotcar_poses(std::string_view s, RobotCarPoses& out) {
  if (s == "ins") out = RobotCarPoses::kIns;
  else if (s == "vo") out = RobotCarPoses::kVo;
  else if (s == "vo+ins") out = RobotCarPoses::kVoIns;
  else return false;
  return true;
}

std::vector<InsRow> read_robotcar_ins(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<InsRow> out;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (n == 1) return check_header(line, kInsColumns, file);
    if (text::trim(line).empty()) return;
    const auto f = row_fields(line, kInsColumns, file, n);
    InsRow r;
    r.line = n;
    r.t_us = stamp_field(f[0], kInsColumns[0], file, n);
    r.status = std::string(f[1]);
    r.lat = number_field(f[2], kInsColumns[2], file, n);
    r.lon = number_field(f[3], kInsColumns[3], file, n);
    r.alt = number_field(f[4], kInsColumns[4], file, n);
    r.vn = number_field(f[9], kInsColumns[9], file, n);
    r.ve = number_field(f[10], kInsColumns[10], file, n);
    r.vd = number_field(f[11], kInsColumns[11], file, n);
    r.roll = number_field(f[12], kInsColumns[12], file, n);
    r.pitch = number_field(f[13], kInsColumns[13], file, n);
    r.yaw = number_field(f[14], kInsColumns[14], file, n);
    if (std::abs(r.lat) > 90.0 || std::abs(r.lon) > 180.0)
      throw DataError(file, n, "latitude/longitude outside the WGS84 range (degrees expected)");
    out.push_back(std::move(r));
  });
  if (body.empty()) throw DataError(file, 0, "empty file (expected a header line)");
  return out;
}

std::vector<VoRow> read_robotcar_vo(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<VoRow> out;
  // gt/radar_odometry.csv appends source_radar_timestamp, destination_radar_timestamp: the
  // header decides how many columns every row has.
  std::size_t extra = 0;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (n == 1) {
      check_header(line, kVoColumns, file, 2);
      extra = text::split(line, ',').size() - std::size(kVoColumns);
      return;
    }
    if (text::trim(line).empty()) return;
    const auto f = row_fields(line, kVoColumns, file, n, extra);
    VoRow r;
    r.line = n;
    r.source_us = stamp_field(f[0], kVoColumns[0], file, n);
    r.destination_us = stamp_field(f[1], kVoColumns[1], file, n);
    r.x = number_field(f[2], kVoColumns[2], file, n);
    r.y = number_field(f[3], kVoColumns[3], file, n);
    r.z = number_field(f[4], kVoColumns[4], file, n);
    r.roll = number_field(f[5], kVoColumns[5], file, n);
    r.pitch = number_field(f[6], kVoColumns[6], file, n);
    r.yaw = number_field(f[7], kVoColumns[7], file, n);
    out.push_back(r);
  });
  if (body.empty()) throw DataError(file, 0, "empty file (expected a header line)");
  return out;
}

std::vector<CameraStamp> read_robotcar_timestamps(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<CameraStamp> out;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (text::trim(line).empty()) return;
    const auto tok = text::split_ws(line);
    if (tok.size() != 2)
      throw DataError(file, n, "expected 'TIMESTAMP CHUNK', found " + std::to_string(tok.size()) +
                                   " fields");
    CameraStamp s;
    s.line = n;
    s.token = std::string(tok[0]);
    s.t_us = stamp_field(tok[0], "timestamp", file, n);
    if (!text::parse_int64(tok[1], s.chunk) || s.chunk < 0)
      throw DataError(file, n, "chunk: expected a non-negative integer, got '" + std::string(tok[1]) + "'");
    out.push_back(std::move(s));
  });
  return out;
}

CameraModel read_robotcar_model(const fs::path& path, int width, int height) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  std::vector<std::vector<double>> rows;
  text::for_each_line(body, [&](std::int64_t n, std::string_view line) {
    if (text::trim(line).empty()) return;
    std::vector<double> v;
    for (auto t : text::split_ws(line)) v.push_back(number_field(t, "value", file, n));
    const std::size_t want = 4;
    if (v.size() != want)
      throw DataError(file, n, "expected 4 numbers, found " + std::to_string(v.size()));
    rows.push_back(std::move(v));
  });
  if (rows.size() != 5)
    throw DataError(file, 0, "expected 5 lines (fx fy cx cy, then the 4x4 G_camera_image), found " +
                                 std::to_string(rows.size()));
  CameraModel c;
  c.fx = rows[0][0];
  c.fy = rows[0][1];
  c.cx = rows[0][2];
  c.cy = rows[0][3];
  c.width = width;
  c.height = height;
  c.source = "robotcar:" + path.stem().string();
  if (c.fx <= 0 || c.fy <= 0) throw DataError(file, 1, "focal lengths must be positive");
  return c;
}

Eigen::Matrix4d read_robotcar_extrinsics(const fs::path& path) {
  const std::string file = path.string();
  const std::string body = read_file(path);
  const auto tok = text::split_ws(body);
  if (tok.size() != 6)
    throw DataError(file, 1, "expected 'x y z roll pitch yaw', found " + std::to_string(tok.size()) + " values");
  double v[6];
  for (int i = 0; i < 6; ++i) v[i] = number_field(tok[static_cast<std::size_t>(i)], "value", file, 1);
  Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
  G.topLeftCorner<3, 3>() = rpy_matrix(v[3], v[4], v[5]);
  G.topRightCorner<3, 1>() = Eigen::Vector3d(v[0], v[1], v[2]);
  return G;
}

fs::path robotcar_default_models() { return find_data("robotcar/models", DGKIT_CONVERT_DATA_DIR); }
fs::path robotcar_default_extrinsics() { return find_data("robotcar/extrinsics", DGKIT_CONVERT_DATA_DIR); }

ReaderInfo RobotCarReader::info() const {
  return {"robotcar", "Oxford (Radar) RobotCar runs (YYYY-MM-DD-HH-MM-SS/, INS + VO + Bayer camera)",
          "docs/source-robotcar.md"};
}

SourceSequence RobotCarReader::read(const fs::path& run_in) const {
  std::error_code ec;
  fs::path run = run_in;
  if (run.filename().empty()) run = run.parent_path();
  if (!fs::is_directory(run, ec)) throw DataError(run.string(), 0, "RobotCar run folder not found");
  const Camera* cam = find_camera(opts_.camera);
  if (!cam) throw UsageError("--camera: unknown RobotCar camera '" + opts_.camera + "'");

  SourceSequence seq;
  seq.name = run.filename().string();
  seq.env = opts_.env.empty() ? seq.name : opts_.env;
  seq.source = run_in.string();
  if (!text::is_safe_name(seq.name))
    throw DataError(run.string(), 0, "run folder name is not usable as a sequence name ([A-Za-z0-9_.+-])");

  // INS: the global reference of every pose mode.
  const fs::path ins_file = run / "gps" / "ins.csv";
  if (!fs::exists(ins_file, ec))
    throw DataError(ins_file.string(), 0, "missing (every --poses mode needs the INS solution)");
  const std::vector<InsRow> ins = read_robotcar_ins(ins_file);
  if (ins.empty()) throw DataError(ins_file.string(), 0, "no INS rows");
  for (std::size_t i = 0; i < ins.size();) {
    if (ins[i].status == kGoodStatus) { ++i; continue; }
    std::size_t j = i;
    while (j < ins.size() && ins[j].status == ins[i].status) ++j;
    seq.qa.push_back({seq.name, "ins_status", static_cast<std::int64_t>(i),
                      ins_file.string() + " lines " + std::to_string(ins[i].line) + "-" +
                          std::to_string(ins[j - 1].line) + " (" + std::to_string(j - i) +
                          " rows): " + ins[i].status + ", not " + kGoodStatus});
    i = j;
  }

  const Rigid veh_from_ins =  // G_vehicle_ins in dgkit axes
      to_dgkit_axes(read_robotcar_extrinsics(
          (opts_.extrinsics.empty() ? robotcar_default_extrinsics() : opts_.extrinsics) / "ins.txt"));
  const Rigid ins_to_veh = veh_from_ins.inverse();

  const GeoPoint anchor_geo{ins.front().lat, ins.front().lon, ins.front().alt};
  const LocalFrame anchor(FrameKind::kEnuWgs84, anchor_geo);
  // The track is built from the rows in order. With --poses ins the INS rows are the pose
  // stream, whose QA in the pipeline reports the dropped rows; otherwise report them here.
  std::vector<std::int64_t> ins_t, ins_line;
  for (const InsRow& r : ins) {
    ins_t.push_back(r.t_us * 1000);
    ins_line.push_back(r.line);
  }
  std::vector<QaFinding> order_qa;
  const std::vector<std::size_t> ins_kept =
      check_order(ins_t, ins_line, seq.name, ins_file.string(), order_qa);
  if (opts_.poses != RobotCarPoses::kIns) seq.qa.insert(seq.qa.end(), order_qa.begin(), order_qa.end());
  InsTrack track;
  for (const std::size_t k : ins_kept) {
    const InsRow& r = ins[k];
    const std::int64_t tn = ins_t[k];
    const GeoPoint g{r.lat, r.lon, r.alt};
    const Eigen::Matrix3d E = anchor.enu_to_frame(g);
    const Rigid T_ins{E * enu_from_ned_rpy(r.roll, r.pitch, r.yaw).toRotationMatrix(), anchor.forward(g)};
    const Rigid T_veh = T_ins * ins_to_veh;
    PoseSample s;
    s.p = T_veh.p;
    s.q = Eigen::Quaterniond(T_veh.R).normalized();
    s.v = E * Eigen::Vector3d(r.ve, r.vn, -r.vd);
    track.t.push_back(tn);
    track.s.push_back(s);
    track.line.push_back(r.line);
  }

  std::vector<std::int64_t> out_t, out_rec;
  std::vector<PoseSample> out_s;
  if (opts_.poses == RobotCarPoses::kIns) {
    // Stream QA of the raw INS stamps happens in the pipeline; pass every row on.
    for (const InsRow& r : ins) {
      const std::int64_t tn = r.t_us * 1000;
      const auto it = std::lower_bound(track.t.begin(), track.t.end(), tn);
      PoseSample s = (it != track.t.end() && *it == tn) ? track.s[static_cast<std::size_t>(it - track.t.begin())]
                                                      : track.at(tn);
      out_t.push_back(tn);
      out_rec.push_back(r.line);
      out_s.push_back(s);
    }
  } else {
    fs::path vo_file = run / "vo" / "vo.csv";
    if (!fs::exists(vo_file, ec) && fs::exists(run / "gt" / "radar_odometry.csv", ec))
      vo_file = run / "gt" / "radar_odometry.csv";
    if (!fs::exists(vo_file, ec))
      throw DataError(vo_file.string(), 0, "missing (needed by --poses vo and vo+ins; use --poses ins)");
    const std::vector<VoRow> vo = read_robotcar_vo(vo_file);
    // Chain into unbroken segments: a row continues the chain when its destination is the
    // previous row's source.
    struct Seg {
      std::vector<std::int64_t> t, rec;
      std::vector<Rigid> T;  // vehicle pose in the segment's first frame
    };
    std::vector<Seg> segs;
    for (std::size_t i = 0; i < vo.size(); ++i) {
      const VoRow& r = vo[i];
      if (i == 0 || r.destination_us != vo[i - 1].source_us) {
        if (i > 0)
          seq.qa.push_back({seq.name, "vo_gap", static_cast<std::int64_t>(i),
                            vo_file.string() + " line " + std::to_string(r.line) + ": destination " +
                                std::to_string(r.destination_us) + " is not the previous source " +
                                std::to_string(vo[i - 1].source_us) + "; VO chain restarted"});
        segs.push_back({});
        segs.back().t.push_back(r.destination_us * 1000);
        segs.back().rec.push_back(r.line);
        segs.back().T.push_back({});
      }
      Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
      G.topLeftCorner<3, 3>() = rpy_matrix(r.roll, r.pitch, r.yaw);
      G.topRightCorner<3, 1>() = Eigen::Vector3d(r.x, r.y, r.z);
      Seg& s = segs.back();
      s.t.push_back(r.source_us * 1000);
      s.rec.push_back(r.line);
      s.T.push_back(s.T.back() * to_dgkit_axes(G));
    }
    for (std::size_t si = 0; si < segs.size(); ++si) {
      const Seg& s = segs[si];
      std::vector<std::size_t> in;  // poses the INS covers
      for (std::size_t k = 0; k < s.t.size(); ++k)
        if (track.covers(s.t[k])) in.push_back(k);
      if (in.size() < s.t.size())
        seq.qa.push_back({seq.name, "vo_outside_ins", static_cast<std::int64_t>(si),
                          "VO segment from line " + std::to_string(s.rec.front()) + ": " +
                              std::to_string(s.t.size() - in.size()) + " of " +
                              std::to_string(s.t.size()) +
                              " poses outside the INS time range; dropped"});
      if (in.empty()) continue;
      Rigid fit;
      if (opts_.poses == RobotCarPoses::kVo) {
        const std::size_t k0 = in.front();
        const PoseSample a = track.at(s.t[k0]);
        fit = Rigid{a.q.toRotationMatrix(), a.p} * s.T[k0].inverse();
      } else {
        // Rotation: chordal mean of R_ins R_vo^T; translation: least squares given it.
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
        for (std::size_t k : in) M += track.at(s.t[k]).q.toRotationMatrix() * s.T[k].R.transpose();
        fit.R = nearest_rotation(M);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (std::size_t k : in) sum += track.at(s.t[k]).p - fit.R * s.T[k].p;
        fit.p = sum / static_cast<double>(in.size());
      }
      const std::size_t first = out_s.size();
      for (std::size_t k : in) {
        const Rigid T = fit * s.T[k];
        PoseSample ps;
        ps.p = T.p;
        ps.q = Eigen::Quaterniond(T.R).normalized();
        if (opts_.poses == RobotCarPoses::kVoIns) ps.v = track.at(s.t[k]).v;
        out_t.push_back(s.t[k]);
        out_rec.push_back(s.rec[k]);
        out_s.push_back(ps);
      }
      if (opts_.poses == RobotCarPoses::kVo) {  // velocity by central differences of the chain
        const std::size_t n = out_s.size() - first;
        for (std::size_t k = 0; n > 1 && k < n; ++k) {
          const std::size_t a = first + (k == 0 ? 0 : k - 1), b = first + (k + 1 == n ? k : k + 1);
          const double dt = static_cast<double>(out_t[b] - out_t[a]) * 1e-9;
          if (dt > 0) out_s[first + k].v = (out_s[b].p - out_s[a].p) / dt;
        }
      }
    }
  }
  for (std::size_t i = 0; i < out_s.size(); ++i) {
    PoseRecord r;
    r.t_ns = out_t[i];
    r.record = out_rec[i];
    r.geo = anchor.reverse(out_s[i].p);
    const Eigen::Matrix3d Et = anchor.enu_to_frame(r.geo).transpose();
    r.q_local = (Eigen::Quaterniond(Et) * out_s[i].q).normalized();
    r.v_local = Et * out_s[i].v;
    seq.poses.push_back(r);
  }

  // Camera.
  const fs::path img_dir = run / cam->dir;
  const fs::path stamps = run / cam->timestamps;
  if (!fs::exists(stamps, ec)) throw DataError(stamps.string(), 0, "missing camera timestamps file");
  const auto st = read_robotcar_timestamps(stamps);
  seq.image_root = fs::absolute(img_dir);
  std::map<std::int64_t, std::pair<std::int64_t, std::int64_t>> chunk_count;  // chunk -> (all, missing)
  std::vector<QaFinding> missing;
  for (std::size_t i = 0; i < st.size(); ++i) {
    fs::path f = img_dir / (st[i].token + ".png");
    if (!fs::exists(f, ec)) f = img_dir / (std::to_string(st[i].t_us) + ".png");  // zero-padded list
    auto& cc = chunk_count[st[i].chunk];
    ++cc.first;
    if (!fs::exists(f, ec)) {
      ++cc.second;
      missing.push_back({seq.name, "missing_image", static_cast<std::int64_t>(i),
                         f.string() + " (chunk " + std::to_string(st[i].chunk) + ")"});
      continue;
    }
    seq.images.push_back({st[i].t_us * 1000, f, static_cast<std::int64_t>(i)});
  }
  for (const auto& [chunk, cc] : chunk_count)
    if (cc.second == cc.first)
      seq.qa.push_back({seq.name, "missing_chunk", chunk,
                        "chunk " + std::to_string(chunk) + ": none of its " + std::to_string(cc.first) +
                            " " + opts_.camera + " images were downloaded"});
  for (auto& m : missing) {
    const std::int64_t chunk = st[static_cast<std::size_t>(m.index)].chunk;
    if (chunk_count[chunk].second != chunk_count[chunk].first) seq.qa.push_back(std::move(m));
  }

  const fs::path models = opts_.models.empty() ? robotcar_default_models() : opts_.models;
  const fs::path model_file = models / (std::string(cam->model) + ".txt");
  if (!fs::exists(model_file, ec))
    throw DataError(model_file.string(), 0, "camera model file not found (--models DIR)");
  seq.camera = read_robotcar_model(model_file, cam->width, cam->height);
  seq.decode.bayer = cam->bayer;
  if (opts_.crop) {
    const auto& c = *opts_.crop;
    if (c[0] < 0 || c[1] < 0 || c[2] <= 0 || c[3] <= 0 || c[0] + c[2] > cam->width || c[1] + c[3] > cam->height)
      throw UsageError("--crop: " + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," +
                       std::to_string(c[2]) + "," + std::to_string(c[3]) + " does not fit the " +
                       std::to_string(cam->width) + "x" + std::to_string(cam->height) + " " +
                       opts_.camera + " image");
    seq.decode.crop_x = c[0];
    seq.decode.crop_y = c[1];
    seq.decode.crop_w = c[2];
    seq.decode.crop_h = c[3];
  }
  seq.decode.lut = opts_.lut;
  return seq;
}

}  // namespace dgkit::convert
