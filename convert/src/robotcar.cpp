// The RobotCar reader: INS track, VO segments fitted to it, camera images and model. The SDK
// files' parsers are in robotcar_files.cpp.
#include "dgkit/convert/robotcar.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/convert/pipeline.hpp"

namespace fs = std::filesystem;

namespace dgkit::convert {

namespace {

constexpr const char* kGoodStatus = "INS_SOLUTION_GOOD";

// SDK axes (x forward, y right, z down) <-> dgkit axes (x forward, y left, z up).
const Eigen::Matrix3d kFlip = Eigen::Vector3d(1, -1, -1).asDiagonal();

struct Camera {
  const char* name;        // RobotCarOptions::camera
  const char* dir;         // below the run folder
  const char* timestamps;  // file below the run folder
  const char* model;       // SDK model name
  const char* bayer;
  int width, height;
};

constexpr Camera kCameras[] = {
    {"stereo/centre", "stereo/centre", "stereo.timestamps", "stereo_narrow_left", "GBRG", 1280, 960},
    {"stereo/left", "stereo/left", "stereo.timestamps", "stereo_wide_left", "GBRG", 1280, 960},
    {"stereo/right", "stereo/right", "stereo.timestamps", "stereo_wide_right", "GBRG", 1280, 960},
    {"mono_left", "mono_left", "mono_left.timestamps", "mono_left", "RGGB", 1024, 1024},
    {"mono_right", "mono_right", "mono_right.timestamps", "mono_right", "RGGB", 1024, 1024},
    {"mono_rear", "mono_rear", "mono_rear.timestamps", "mono_rear", "RGGB", 1024, 1024},
};

const Camera* find_camera(const std::string& name) {
  for (const Camera& c : kCameras)
    if (name == c.name) return &c;
  return nullptr;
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

std::string RobotCarOptions::check() const {
  const Camera* cam = find_camera(camera);
  if (!cam) {
    std::string names;
    for (std::size_t i = 0; i < std::size(kCameras); ++i)
      names += (i == 0 ? "" : i + 1 == std::size(kCameras) ? " or " : ", ") + std::string(kCameras[i].name);
    return "camera = '" + camera + "': unknown RobotCar camera; expected " + names;
  }
  if (crop) {
    const auto& c = *crop;
    if (c[0] < 0 || c[1] < 0 || c[2] <= 0 || c[3] <= 0 || c[0] + c[2] > cam->width || c[1] + c[3] > cam->height)
      return "crop = " + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + "," +
             std::to_string(c[3]) + ": does not fit the " + std::to_string(cam->width) + "x" +
             std::to_string(cam->height) + " " + camera + " image";
  }
  return {};
}

ReaderInfo RobotCarReader::info() const {
  return {"robotcar", "Oxford (Radar) RobotCar runs (YYYY-MM-DD-HH-MM-SS/, INS + VO + Bayer camera)",
          "docs/source-robotcar.md"};
}

namespace {

// The run's INS rows, with an "ins_status" finding for each run of rows not INS_SOLUTION_GOOD.
std::vector<InsRow> read_ins(const fs::path& ins_file, SourceSequence& seq) {
  std::error_code ec;
  if (!fs::exists(ins_file, ec))
    throw DataError(ins_file.string(), 0, "missing (every poses mode needs the INS solution)");
  std::vector<InsRow> ins = read_robotcar_ins(ins_file);
  if (ins.empty()) throw DataError(ins_file.string(), 0, "no INS rows");
  for (std::size_t i = 0; i < ins.size();) {
    if (ins[i].status == kGoodStatus) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < ins.size() && ins[j].status == ins[i].status) ++j;
    seq.qa.push_back({seq.name, "ins_status", static_cast<std::int64_t>(i),
                      ins_file.string() + " lines " + std::to_string(ins[i].line) + "-" +
                          std::to_string(ins[j - 1].line) + " (" + std::to_string(j - i) + " rows): " + ins[i].status +
                          ", not " + kGoodStatus});
    i = j;
  }
  return ins;
}

// The INS vehicle poses in the anchor frame, built from the rows whose stamps increase. Their
// order findings go to seq when report_order: with --poses ins the INS rows are the pose stream,
// whose QA in the pipeline reports the dropped rows.
InsTrack ins_track(const std::vector<InsRow>& ins, const LocalFrame& anchor, const Rigid& ins_to_veh,
                   const std::string& ins_file, bool report_order, SourceSequence& seq) {
  std::vector<std::int64_t> ins_t, ins_line;
  for (const InsRow& r : ins) {
    ins_t.push_back(r.t_us * 1000);
    ins_line.push_back(r.line);
  }
  std::vector<QaFinding> order_qa;
  const std::vector<std::size_t> kept = check_order(ins_t, ins_line, seq.name, ins_file, order_qa);
  if (report_order) seq.qa.insert(seq.qa.end(), order_qa.begin(), order_qa.end());
  InsTrack track;
  for (const std::size_t k : kept) {
    const InsRow& r = ins[k];
    const GeoPoint g{r.lat, r.lon, r.alt};
    const Eigen::Matrix3d E = anchor.enu_to_frame(g);
    const Rigid T_ins{E * enu_from_ned_rpy(r.roll, r.pitch, r.yaw).toRotationMatrix(), anchor.forward(g)};
    const Rigid T_veh = T_ins * ins_to_veh;
    PoseSample s;
    s.p = T_veh.p;
    s.q = Eigen::Quaterniond(T_veh.R).normalized();
    s.v = E * Eigen::Vector3d(r.ve, r.vn, -r.vd);
    track.t.push_back(ins_t[k]);
    track.s.push_back(s);
    track.line.push_back(r.line);
  }
  return track;
}

// Vehicle poses in the anchor frame with their source records, in stream order.
struct PoseStream {
  std::vector<std::int64_t> t, rec;
  std::vector<PoseSample> s;
};

// --poses ins: every INS row (the pipeline's stream QA sees the raw stamps) at the track's pose.
PoseStream ins_poses(const std::vector<InsRow>& ins, const InsTrack& track) {
  PoseStream out;
  for (const InsRow& r : ins) {
    const std::int64_t tn = r.t_us * 1000;
    const auto it = std::lower_bound(track.t.begin(), track.t.end(), tn);
    out.t.push_back(tn);
    out.rec.push_back(r.line);
    out.s.push_back((it != track.t.end() && *it == tn) ? track.s[static_cast<std::size_t>(it - track.t.begin())]
                                                       : track.at(tn));
  }
  return out;
}

// An unbroken VO chain: vehicle poses in the segment's first frame.
struct VoSegment {
  std::vector<std::int64_t> t, rec;
  std::vector<Rigid> T;
};

// Chains the VO rows into unbroken segments: a row continues the chain when its destination is
// the previous row's source; each restart is a "vo_gap" finding.
std::vector<VoSegment> chain_vo(const std::vector<VoRow>& vo, const std::string& vo_file, SourceSequence& seq) {
  std::vector<VoSegment> segs;
  for (std::size_t i = 0; i < vo.size(); ++i) {
    const VoRow& r = vo[i];
    if (i == 0 || r.destination_us != vo[i - 1].source_us) {
      if (i > 0)
        seq.qa.push_back({seq.name, "vo_gap", static_cast<std::int64_t>(i),
                          vo_file + " line " + std::to_string(r.line) + ": destination " +
                              std::to_string(r.destination_us) + " is not the previous source " +
                              std::to_string(vo[i - 1].source_us) + "; VO chain restarted"});
      segs.push_back({});
      segs.back().t.push_back(r.destination_us * 1000);
      segs.back().rec.push_back(r.line);
      segs.back().T.push_back({});
    }
    VoSegment& s = segs.back();
    s.t.push_back(r.source_us * 1000);
    s.rec.push_back(r.line);
    s.T.push_back(s.T.back() * to_dgkit_axes(robotcar_sdk_transform(r.x, r.y, r.z, r.roll, r.pitch, r.yaw)));
  }
  return segs;
}

// The transform placing a segment in the anchor frame, from its poses the INS covers (in):
// --poses vo anchors the first of them at the INS pose; vo+ins fits the rotation (chordal mean
// of R_ins R_vo^T) and then the translation (least squares given it) to all of them.
Rigid fit_segment(const VoSegment& s, const std::vector<std::size_t>& in, const InsTrack& track, RobotCarPoses poses) {
  if (poses == RobotCarPoses::kVo) {
    const std::size_t k0 = in.front();
    const PoseSample a = track.at(s.t[k0]);
    return Rigid{a.q.toRotationMatrix(), a.p} * s.T[k0].inverse();
  }
  Rigid fit;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (std::size_t k : in) M += track.at(s.t[k]).q.toRotationMatrix() * s.T[k].R.transpose();
  fit.R = nearest_rotation(M);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k : in) sum += track.at(s.t[k]).p - fit.R * s.T[k].p;
  fit.p = sum / static_cast<double>(in.size());
  return fit;
}

// Appends a segment's covered poses placed by fit. Velocity: the INS's (vo+ins), or central
// differences of the chain (vo).
void append_segment(const VoSegment& s, const std::vector<std::size_t>& in, const Rigid& fit, const InsTrack& track,
                    RobotCarPoses poses, PoseStream& out) {
  const std::size_t first = out.s.size();
  for (std::size_t k : in) {
    const Rigid T = fit * s.T[k];
    PoseSample ps;
    ps.p = T.p;
    ps.q = Eigen::Quaterniond(T.R).normalized();
    if (poses == RobotCarPoses::kVoIns) ps.v = track.at(s.t[k]).v;
    out.t.push_back(s.t[k]);
    out.rec.push_back(s.rec[k]);
    out.s.push_back(ps);
  }
  if (poses != RobotCarPoses::kVo) return;
  const std::size_t n = out.s.size() - first;
  for (std::size_t k = 0; n > 1 && k < n; ++k) {
    const std::size_t a = first + (k == 0 ? 0 : k - 1), b = first + (k + 1 == n ? k : k + 1);
    const double dt = static_cast<double>(out.t[b] - out.t[a]) * 1e-9;
    if (dt > 0) out.s[first + k].v = (out.s[b].p - out.s[a].p) / dt;
  }
}

// --poses vo and vo+ins: the run's VO (vo/vo.csv, else gt/radar_odometry.csv) in segments, each
// placed on the INS; poses outside the INS time range are dropped ("vo_outside_ins").
PoseStream vo_poses(const fs::path& run, const InsTrack& track, RobotCarPoses poses, SourceSequence& seq) {
  std::error_code ec;
  fs::path vo_file = run / "vo" / "vo.csv";
  if (!fs::exists(vo_file, ec) && fs::exists(run / "gt" / "radar_odometry.csv", ec))
    vo_file = run / "gt" / "radar_odometry.csv";
  if (!fs::exists(vo_file, ec))
    throw DataError(vo_file.string(), 0, "missing (needed by poses = vo and vo+ins; use poses = ins)");
  const std::vector<VoSegment> segs = chain_vo(read_robotcar_vo(vo_file), vo_file.string(), seq);
  PoseStream out;
  for (std::size_t si = 0; si < segs.size(); ++si) {
    const VoSegment& s = segs[si];
    std::vector<std::size_t> in;  // poses the INS covers
    for (std::size_t k = 0; k < s.t.size(); ++k)
      if (track.covers(s.t[k])) in.push_back(k);
    if (in.size() < s.t.size())
      seq.qa.push_back({seq.name, "vo_outside_ins", static_cast<std::int64_t>(si),
                        "VO segment from line " + std::to_string(s.rec.front()) + ": " +
                            std::to_string(s.t.size() - in.size()) + " of " + std::to_string(s.t.size()) +
                            " poses outside the INS time range; dropped"});
    if (!in.empty()) append_segment(s, in, fit_segment(s, in, track, poses), track, poses, out);
  }
  return out;
}

// The poses as records: geodetic position, attitude and velocity in the local ENU axes.
void add_pose_records(const PoseStream& out, const LocalFrame& anchor, SourceSequence& seq) {
  for (std::size_t i = 0; i < out.s.size(); ++i) {
    PoseRecord r;
    r.t_ns = out.t[i];
    r.record = out.rec[i];
    r.geo = anchor.reverse(out.s[i].p);
    const Eigen::Matrix3d Et = anchor.enu_to_frame(r.geo).transpose();
    r.q_local = (Eigen::Quaterniond(Et) * out.s[i].q).normalized();
    r.v_local = Et * out.s[i].v;
    seq.poses.push_back(r);
  }
}

// The camera's images listed in its timestamps file (by token, else the zero-padded list's
// stamp); a missing image is a "missing_image" finding, a chunk none of whose images were
// downloaded one "missing_chunk" finding.
void read_images(const fs::path& run, const Camera& cam, SourceSequence& seq) {
  std::error_code ec;
  const fs::path img_dir = run / cam.dir;
  const fs::path stamps = run / cam.timestamps;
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
                        "chunk " + std::to_string(chunk) + ": none of its " + std::to_string(cc.first) + " " +
                            cam.name + " images were downloaded"});
  for (auto& m : missing) {
    const std::int64_t chunk = st[static_cast<std::size_t>(m.index)].chunk;
    if (chunk_count[chunk].second != chunk_count[chunk].first) seq.qa.push_back(std::move(m));
  }
}

// The camera model (SDK model file) and how to decode the images: Bayer pattern, crop, LUT.
void set_camera(const RobotCarOptions& opts, const Camera& cam, SourceSequence& seq) {
  std::error_code ec;
  const fs::path models = opts.models.empty() ? robotcar_default_models() : opts.models;
  const fs::path model_file = models / (std::string(cam.model) + ".txt");
  if (!fs::exists(model_file, ec))
    throw DataError(model_file.string(), 0, "camera model file not found (models = the SDK models folder)");
  seq.camera = read_robotcar_model(model_file, cam.width, cam.height);
  seq.decode.bayer = cam.bayer;
  if (opts.crop) {
    seq.decode.crop_x = (*opts.crop)[0];
    seq.decode.crop_y = (*opts.crop)[1];
    seq.decode.crop_w = (*opts.crop)[2];
    seq.decode.crop_h = (*opts.crop)[3];
  }
  seq.decode.lut = opts.lut;
}

}  // namespace

SourceSequence RobotCarReader::read(const fs::path& run_in) const {
  std::error_code ec;
  fs::path run = run_in;
  if (run.filename().empty()) run = run.parent_path();
  if (!fs::is_directory(run, ec)) throw DataError(run.string(), 0, "RobotCar run folder not found");
  throw_if_invalid(opts_.check());
  const Camera& cam = *find_camera(opts_.camera);

  SourceSequence seq;
  seq.name = run.filename().string();
  seq.env = opts_.env.empty() ? seq.name : opts_.env;
  seq.source = run_in.string();
  if (!text::is_safe_name(seq.name))
    throw DataError(run.string(), 0, "run folder name is not usable as a sequence name ([A-Za-z0-9_.+-])");

  // INS: the global reference of every pose mode.
  const fs::path ins_file = run / "gps" / "ins.csv";
  const std::vector<InsRow> ins = read_ins(ins_file, seq);
  const Rigid veh_from_ins =  // G_vehicle_ins in dgkit axes
      to_dgkit_axes(read_robotcar_extrinsics(
          (opts_.extrinsics.empty() ? robotcar_default_extrinsics() : opts_.extrinsics) / "ins.txt"));
  const LocalFrame anchor(FrameKind::kEnuWgs84, GeoPoint{ins.front().lat, ins.front().lon, ins.front().alt});
  const bool ins_only = opts_.poses == RobotCarPoses::kIns;
  const InsTrack track = ins_track(ins, anchor, veh_from_ins.inverse(), ins_file.string(), !ins_only, seq);
  add_pose_records(ins_only ? ins_poses(ins, track) : vo_poses(run, track, opts_.poses, seq), anchor, seq);

  read_images(run, cam, seq);
  set_camera(opts_, cam, seq);
  return seq;
}

}  // namespace dgkit::convert
