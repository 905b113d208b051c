// Raw-format writers of dgsynth (writers.hpp): KITTI raw drives, RobotCar runs, CARLA logs.
#include "dgkit/synth/writers.hpp"

#include <GeographicLib/UTMUPS.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"
#include "drive_random.hpp"

namespace fs = std::filesystem;

namespace dgkit::synth {

namespace {

using detail::Rng;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kGravity = 9.80665;
constexpr double kRad2Deg = 180.0 / std::numbers::pi;
const Matrix3d kFlip = Vector3d(1, -1, -1).asDiagonal();   // SDK FRD axes <-> dgkit FLU axes
const Matrix3d kCarlaS = Vector3d(1, -1, 1).asDiagonal();  // CARLA (left-handed) <-> ENU

// Default log clocks (UTC ns since the epoch).
constexpr std::int64_t kKittiStart = 1317034800LL * 1000000000LL;     // 2011-09-26 11:00:00
constexpr std::int64_t kRobotCarStart = 1418131262LL * 1000000000LL;  // 2014-12-09 13:21:02
constexpr std::int64_t kCarlaFrame0 = 1000;                           // first recorder frame id

std::string g(double v) { return text::format_double(v == 0.0 ? 0.0 : v); }  // no "-0"

// Broken-down UTC time of ns since the epoch.
struct Civil {
  int year, month, day, hour, minute, second;
  std::int64_t nanos;
};
Civil civil(std::int64_t ns) {
  using namespace std::chrono;
  const std::int64_t s = ns >= 0 ? ns / 1000000000 : (ns - 999999999) / 1000000000;
  const sys_seconds tp{seconds{s}};
  const auto day = floor<days>(tp);
  const year_month_day ymd{day};
  const hh_mm_ss hms{tp - day};
  return {static_cast<int>(ymd.year()),
          static_cast<int>(static_cast<unsigned>(ymd.month())),
          static_cast<int>(static_cast<unsigned>(ymd.day())),
          static_cast<int>(hms.hours().count()),
          static_cast<int>(hms.minutes().count()),
          static_cast<int>(hms.seconds().count()),
          ns - s * 1000000000};
}

std::string kitti_stamp(std::int64_t ns) {
  const Civil c = civil(ns);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%02d.%09lld", c.year, c.month, c.day, c.hour, c.minute,
                c.second, static_cast<long long>(c.nanos));
  return buf;
}

std::string seconds_string(std::int64_t ns) {  // exact decimal seconds (TUM files)
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld.%09lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>(ns % 1000000000));
  return buf;
}

// The true pose of a state: position, attitude, velocity in the frame (ENU of the origin).
struct Pose {
  Vector3d p;
  Matrix3d R;
  Vector3d v;
};
Pose truth(const VehicleState& s) {
  return {Vector3d(s.x, s.y, s.z), quat_from_rpy(s.roll, s.pitch, s.yaw).toRotationMatrix(),
          s.speed * Vector3d(std::cos(s.yaw), std::sin(s.yaw), 0.0)};
}

Matrix3d small_rotation(const Vector3d& w) {
  const double a = w.norm();
  return a < 1e-15 ? Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// GNSS/INS noise: white position/attitude/velocity noise, Gauss-Markov position bias, a
// constant heading bias.
class InsNoise {
 public:
  InsNoise(const NoiseOptions& o, std::uint64_t seed, std::uint64_t stream) : o_(o), rng_(seed, stream) {
    if (!o.enabled) return;
    for (int i = 0; i < 3; ++i) bias_[i] = sigma(i) * rng_.normal();
    yaw_bias_ = o.yaw_bias_rad * rng_.normal();
  }
  void apply(Pose& x, double dt) {
    if (!o_.enabled) return;
    const double phi = std::exp(-dt / o_.pos_bias_tau_s);
    for (int i = 0; i < 3; ++i) bias_[i] = phi * bias_[i] + sigma(i) * std::sqrt(1 - phi * phi) * rng_.normal();
    Vector3d white(rng_.normal(), rng_.normal(), 2.0 * rng_.normal());
    x.p += bias_ + o_.pos_white_m * white;
    const Vector3d dw(rng_.normal(), rng_.normal(), rng_.normal());
    x.R = Eigen::AngleAxisd(yaw_bias_, Vector3d::UnitZ()).toRotationMatrix() * x.R *
          small_rotation(o_.att_white_rad * dw);
    x.v += o_.vel_white_mps * Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
  }
  double imu_noise(double sigma_v) { return o_.enabled ? sigma_v * rng_.normal() : 0.0; }

 private:
  double sigma(int axis) const { return o_.pos_bias_m * (axis == 2 ? 2.0 : 1.0); }
  NoiseOptions o_;
  Rng rng_;
  Vector3d bias_ = Vector3d::Zero();
  double yaw_bias_ = 0.0;
};

// A frame position with attitude and velocity in the local ENU axes at it (what GNSS/INS
// units report).
struct Geo {
  GeoPoint geo;
  Vector3d rpy;      // dgkit convention, local ENU axes
  Vector3d v_local;  // ENU at the point
  Matrix3d R_local;
};
Geo to_geo(const LocalFrame& f, const Pose& x) {
  Geo g;
  g.geo = f.reverse(x.p);
  const Matrix3d Et = f.enu_to_frame(g.geo).transpose();
  g.R_local = Et * x.R;
  g.rpy = rpy_from_quat(Eigen::Quaterniond(g.R_local));
  g.v_local = Et * x.v;
  return g;
}

struct Schedule {
  std::size_t per_image = 0;        // integration steps per camera frame
  std::vector<std::size_t> images;  // state index of each camera frame
  std::vector<std::size_t> poses;   // state index of each pose-stream sample
  std::set<std::size_t> all;        // ground-truth rows
};

std::size_t ratio(double a, double b) {
  const double r = a / b;
  return std::abs(r - std::round(r)) < 1e-9 && r >= 1 ? static_cast<std::size_t>(std::llround(r)) : 0;
}

Schedule schedule(const Drive& d, const LogOptions& o) {
  Schedule s;
  const double step_hz = 1.0 / d.step_s;
  s.per_image = ratio(step_hz, o.rate_hz);
  for (std::int64_t k = 0; k < o.frames; ++k) s.images.push_back(static_cast<std::size_t>(k) * s.per_image);
  if (o.format == RawFormat::kRobotCar) {
    const std::size_t per_ins = ratio(step_hz, o.ins_rate_hz);
    for (std::size_t k = 0; k <= s.images.back() + per_ins - 1; k += per_ins) s.poses.push_back(k);
  } else {
    s.poses = s.images;
  }
  s.all.insert(s.images.begin(), s.images.end());
  s.all.insert(s.poses.begin(), s.poses.end());
  return s;
}

std::int64_t t_ns_of(const Drive& d, std::size_t k, std::int64_t start) {
  return start + std::llround(static_cast<double>(k) * d.step_s * 1e9);
}

std::int64_t default_start(RawFormat f) {
  switch (f) {
    case RawFormat::kKitti: return kKittiStart;
    case RawFormat::kRobotCar: return kRobotCarStart;
    case RawFormat::kCarla: return 0;
  }
  return 0;
}

std::string ground_truth_csv(const Drive& d, const Schedule& s, const LogOptions& o, std::int64_t start) {
  std::string out = "t_ns,x,y,z,yaw,pitch,roll,lat,lon,alt,speed,yaw_rate,steer\n";
  for (std::size_t k : s.all) {
    const VehicleState& st = d.states[k];
    const GeoPoint geo = o.frame.reverse({st.x, st.y, st.z});
    out += std::to_string(t_ns_of(d, k, start)) + "," + g(st.x) + "," + g(st.y) + "," + g(st.z) + "," + g(st.yaw) +
           "," + g(st.pitch) + "," + g(st.roll) + "," + g(geo.lat) + "," + g(geo.lon) + "," + g(geo.alt) + "," +
           g(st.speed) + "," + g(st.yaw_rate) + "," + g(st.steer) + "\n";
  }
  return out;
}

std::string ground_truth_tum(const Drive& d, const Schedule& s, std::int64_t start) {
  std::string out = "# dgsynth ground truth: t x y z qx qy qz qw (ENU of the origin in synth.json)\n";
  for (std::size_t k : s.all) {
    const VehicleState& st = d.states[k];
    const Eigen::Quaterniond q = quat_from_rpy(st.roll, st.pitch, st.yaw);
    out += seconds_string(t_ns_of(d, k, start)) + " " + g(st.x) + " " + g(st.y) + " " + g(st.z) + " " + g(q.x()) + " " +
           g(q.y()) + " " + g(q.z()) + " " + g(q.w()) + "\n";
  }
  return out;
}

// Specific force and angular rate of a state (what an IMU measures), in the frame axes.
void imu(const VehicleState& st, Vector3d& f, Vector3d& w) {
  const Vector3d fwd(std::cos(st.yaw), std::sin(st.yaw), 0.0), left(-std::sin(st.yaw), std::cos(st.yaw), 0.0);
  f = st.accel * fwd + st.speed * st.yaw_rate * left + Vector3d(0, 0, kGravity);
  w = Vector3d(0, 0, st.yaw_rate);
}

// --- KITTI raw ------------------------------------------------------------------------------

void kitti(const Drive& d, const LogOptions& o, const Schedule& s, std::int64_t start, RawLog& log) {
  const Civil c = civil(start);
  char date[16];
  std::snprintf(date, sizeof date, "%04d_%02d_%02d", c.year, c.month, c.day);
  const std::string number = o.name.empty() ? "0001" : o.name;
  const std::string drive = std::string(date) + "/" + date + "_drive_" + number + "_sync";
  log.inputs.push_back(drive);

  // Calibration: the rendered camera as the rectified image_02 (all four rows alike; the
  // colour pair 02/03 and grey pair 00/01 with the KITTI stereo baseline of 0.54 m).
  const CameraModel& k = o.camera;
  std::string calib = "calib_time: 09-Jan-2012 13:57:47\ncorner_dist: 9.950000e-02\n";
  const double tx[4] = {0.0, -0.54 * k.fx, 0.06 * k.fx, -0.48 * k.fx};
  for (int cam = 0; cam < 4; ++cam) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "S_%02d: %d %d\nK_%02d: %s 0 %s 0 %s %s 0 0 1\nD_%02d: 0 0 0 0 0\n"
                  "R_%02d: 1 0 0 0 1 0 0 0 1\nT_%02d: %s 0 0\nS_rect_%02d: %d %d\n"
                  "R_rect_%02d: 1 0 0 0 1 0 0 0 1\nP_rect_%02d: %s 0 %s %s 0 %s %s 0 0 0 1 0\n",
                  cam, k.width, k.height, cam, g(k.fx).c_str(), g(k.cx).c_str(), g(k.fy).c_str(), g(k.cy).c_str(), cam,
                  cam, cam, g(tx[cam] / k.fx).c_str(), cam, k.width, k.height, cam, cam, g(k.fx).c_str(),
                  g(k.cx).c_str(), g(tx[cam]).c_str(), g(k.fy).c_str(), g(k.cy).c_str());
    calib += buf;
  }
  log.files.emplace_back(std::string(date) + "/calib_cam_to_cam.txt", calib);

  // OXTS packets at the camera stamps.
  InsNoise noise(o.noise, o.seed, 1);
  std::string stamps;
  const double dt = 1.0 / o.rate_hz;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const VehicleState& st = d.states[s.poses[i]];
    Pose x = truth(st);
    noise.apply(x, dt);
    const Geo geo = to_geo(o.frame, x);
    const Vector3d v_body = x.R.transpose() * x.v;
    Vector3d f, w;
    imu(st, f, w);
    const Vector3d f_body = x.R.transpose() * f, w_body = x.R.transpose() * w;
    const Matrix3d Rlevel = Eigen::AngleAxisd(st.yaw, Vector3d::UnitZ()).toRotationMatrix();
    const Vector3d f_level = Rlevel.transpose() * f;
    const double acc = o.noise.enabled ? o.noise.pos_white_m + o.noise.pos_bias_m : 0.001;
    const double vacc = o.noise.enabled ? o.noise.vel_white_mps : 0.001;
    const double vals[25] = {geo.geo.lat,
                             geo.geo.lon,
                             geo.geo.alt,
                             geo.rpy.x(),
                             geo.rpy.y(),
                             geo.rpy.z(),
                             geo.v_local.y(),
                             geo.v_local.x(),
                             v_body.x(),
                             v_body.y(),
                             geo.v_local.z(),
                             f_body.x() + noise.imu_noise(0.02),
                             f_body.y() + noise.imu_noise(0.02),
                             f_body.z() + noise.imu_noise(0.02),
                             f_level.x(),
                             f_level.y(),
                             f_level.z(),
                             w_body.x() + noise.imu_noise(0.0005),
                             w_body.y() + noise.imu_noise(0.0005),
                             w_body.z() + noise.imu_noise(0.0005),
                             w.x(),
                             w.y(),
                             w.z(),
                             acc,
                             vacc};
    std::string line;
    for (double v : vals) line += g(v) + " ";
    line += "4 10 4 4 6\n";  // navstat, numsats, posmode, velmode, orimode (RTK, as KITTI)
    char name[32];
    std::snprintf(name, sizeof name, "%010zu", i);
    log.files.emplace_back(drive + "/oxts/data/" + name + ".txt", line);
    stamps += kitti_stamp(t_ns_of(d, s.poses[i], start)) + "\n";
  }
  log.files.emplace_back(drive + "/oxts/timestamps.txt", stamps);
  log.files.emplace_back(drive + "/image_02/timestamps.txt", stamps);  // same clock (synchronised)
  for (std::size_t i = 0; i < s.images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%010zu", i);
    log.images.push_back({s.images[i], t_ns_of(d, s.images[i], start), {drive + "/image_02/data/" + name + ".png"}});
  }
}

// --- RobotCar ----------------------------------------------------------------------------------

char utm_band(double lat) {
  static const char* bands = "CDEFGHJKLMNPQRSTUVWXX";
  const int i = std::clamp(static_cast<int>(std::floor((lat + 80.0) / 8.0)), 0, 20);
  return bands[i];
}

void robotcar(const Drive& d, const LogOptions& o, const Schedule& s, std::int64_t start, RawLog& log) {
  const Civil c = civil(start);
  char folder[32];
  std::snprintf(folder, sizeof folder, "%04d-%02d-%02d-%02d-%02d-%02d", c.year, c.month, c.day, c.hour, c.minute,
                c.second);
  const std::string run = o.name.empty() ? folder : o.name;
  log.inputs.push_back(run);
  const std::int64_t start_us = start / 1000;
  const auto us = [&](std::size_t k) { return start_us + std::llround(static_cast<double>(k) * d.step_s * 1e6); };

  // INS: the INS pose is the vehicle pose times the SDK extrinsics (G_vehicle_ins, SDK axes).
  const Matrix3d G_R = kFlip * o.robotcar_G_vehicle_ins.topLeftCorner<3, 3>() * kFlip;
  const Vector3d G_p = kFlip * o.robotcar_G_vehicle_ins.topRightCorner<3, 1>();
  InsNoise noise(o.noise, o.seed, 2);
  std::string ins =
      "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,"
      "velocity_north,velocity_east,velocity_down,roll,pitch,yaw\n";
  const double dt = 1.0 / o.ins_rate_hz;
  for (std::size_t k : s.poses) {
    const VehicleState& st = d.states[k];
    Pose x = truth(st);
    const Vector3d lever = x.R * G_p;
    x.p += lever;
    x.v += Vector3d(0, 0, st.yaw_rate).cross(lever);
    x.R = x.R * G_R;
    noise.apply(x, dt);
    const Geo geo = to_geo(o.frame, x);
    int zone;
    bool northp;
    double easting, northing;
    GeographicLib::UTMUPS::Forward(geo.geo.lat, geo.geo.lon, zone, northp, easting, northing);
    const double ned_yaw = wrap_angle(std::numbers::pi / 2 - geo.rpy.z());
    ins += std::to_string(us(k)) + ",INS_SOLUTION_GOOD," + g(geo.geo.lat) + "," + g(geo.geo.lon) + "," +
           g(geo.geo.alt) + "," + g(northing) + "," + g(easting) + "," + g(-geo.geo.alt) + "," + std::to_string(zone) +
           utm_band(geo.geo.lat) + "," + g(geo.v_local.y()) + "," + g(geo.v_local.x()) + "," + g(-geo.v_local.z()) +
           "," + g(geo.rpy.x()) + "," + g(-geo.rpy.y()) + "," + g(ned_yaw) + "\n";
  }
  log.files.emplace_back(run + "/gps/ins.csv", ins);

  // VO between consecutive camera frames: the source frame's pose in the destination's, SDK
  // axes, with scale, translation and rotation noise per step (so the chain drifts).
  Rng vo_rng(o.seed, 3);
  std::string vo = "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw\n";
  for (std::size_t i = 1; i < s.images.size(); ++i) {
    const Pose a = truth(d.states[s.images[i - 1]]), b = truth(d.states[s.images[i]]);
    Matrix3d R = a.R.transpose() * b.R;
    Vector3d p = a.R.transpose() * (b.p - a.p);
    if (o.noise.enabled) {
      const NoiseOptions& n = o.noise;
      p *= 1.0 + n.vo_scale_sigma * vo_rng.normal();
      p += n.vo_trans_sigma_m * Vector3d(vo_rng.normal(), vo_rng.normal(), vo_rng.normal());
      R = R * small_rotation(n.vo_rot_sigma_rad * Vector3d(vo_rng.normal(), vo_rng.normal(), vo_rng.normal()));
    }
    const Matrix3d Rs = kFlip * R * kFlip;
    const Vector3d ps = kFlip * p;
    const Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(Rs));
    vo += std::to_string(us(s.images[i])) + "," + std::to_string(us(s.images[i - 1])) + "," + g(ps.x()) + "," +
          g(ps.y()) + "," + g(ps.z()) + "," + g(rpy.x()) + "," + g(rpy.y()) + "," + g(rpy.z()) + "\n";
  }
  log.files.emplace_back(run + "/vo/vo.csv", vo);

  std::string stamps;
  for (std::size_t i = 0; i < s.images.size(); ++i) {
    const std::string ts = std::to_string(us(s.images[i]));
    stamps += ts + " " + std::to_string(1 + i / 200) + "\n";  // chunk numbers from 1
    log.images.push_back({s.images[i], us(s.images[i]) * 1000, {run + "/stereo/centre/" + ts + ".png"}});
  }
  log.files.emplace_back(run + "/stereo.timestamps", stamps);
}

// --- CARLA -----------------------------------------------------------------------------------

std::string fstring(const std::string& v) {
  const auto n = static_cast<std::uint16_t>(v.size());
  std::string out(reinterpret_cast<const char*>(&n), 2);
  return out + v;
}
template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // little-endian, as the recorder
  out.append(b, sizeof(T));
}
void packet(std::string& log, std::uint8_t id, const std::string& payload) {
  put(log, id);
  put(log, static_cast<std::uint32_t>(payload.size()));
  log += payload;
}

void carla(const Drive& d, const LogOptions& o, const Schedule& s, RawLog& log) {
  const std::string route =
      o.name.empty() ? (o.weather.empty() ? "carla" : o.weather) + "_route" + std::to_string(o.seed) : o.name;
  log.inputs.push_back(route);
  log.inputs.push_back("recorder/" + route + ".log");
  // OpenDRIVE header with the georeference (the map frame is the ground-truth frame).
  const GeoPoint& g0 = o.frame.origin();
  log.files.emplace_back(
      o.map_name + ".xodr",
      "<?xml version=\"1.0\" standalone=\"yes\"?>\n<OpenDRIVE>\n  <header revMajor=\"1\" "
      "revMinor=\"4\" name=\"" +
          o.map_name + "\" version=\"1\">\n    <geoReference><![CDATA[+proj=tmerc +lat_0=" + g(g0.lat) +
          " +lon_0=" + g(g0.lon) +
          " +k=1 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs]]></geoReference>\n  </header>\n</OpenDRIVE>\n");

  std::string rec;
  put(rec, static_cast<std::uint16_t>(1));
  rec += fstring("CARLA_RECORDER");
  put(rec, static_cast<std::int64_t>(1700000000 + static_cast<std::int64_t>(o.seed % 100000)));
  rec += fstring("/Game/Carla/Maps/" + o.map_name);
  // CARLA's map frame: the ENU plane at the georeference, altitude 0 (what a reader of the
  // <geoReference> assumes); the same axes as the ground-truth frame, shifted by its altitude.
  const LocalFrame map(FrameKind::kEnuWgs84, {g0.lat, g0.lon, 0.0});
  constexpr std::uint32_t kHero = 24;
  const VehicleParams vp;
  for (std::size_t i = 0; i < s.images.size(); ++i) {
    const VehicleState& st = d.states[s.images[i]];
    const Pose x = truth(st);
    const Vector3d pc = kCarlaS * map.forward(o.frame.reverse(x.p));
    const Matrix3d Rc = kCarlaS * x.R * kCarlaS;
    const double t = static_cast<double>(i) / o.rate_hz;
    nlohmann::ordered_json m;
    m["x"] = pc.x();
    m["y"] = pc.y();
    m["theta"] = std::fmod(std::numbers::pi / 2 - st.yaw + 4 * std::numbers::pi, 2 * std::numbers::pi);
    m["speed"] = st.speed;
    m["steer"] = std::clamp(st.steer / vp.max_steer_rad, -1.0, 1.0);
    m["throttle"] = st.accel > 0 ? std::min(1.0, st.accel / vp.max_accel) : 0.0;
    m["brake"] = st.accel < -0.5 ? 1.0 : 0.0;
    m["command"] = 4;  // LANEFOLLOW
    m["weather"] = o.weather;
    nlohmann::ordered_json em = nlohmann::ordered_json::array();
    for (int r = 0; r < 4; ++r) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int cc = 0; cc < 4; ++cc) row.push_back(r < 3 ? (cc < 3 ? Rc(r, cc) : pc(r)) : (cc < 3 ? 0.0 : 1.0));
      em.push_back(row);
    }
    m["ego_matrix"] = em;
    char num[32];
    std::snprintf(num, sizeof num, "%04zu", i);
    log.files.emplace_back(route + "/measurements/" + num + ".json", m.dump(1) + "\n");
    char rnum[32];
    std::snprintf(rnum, sizeof rnum, "%06lld", static_cast<long long>(kCarlaFrame0 + static_cast<std::int64_t>(i)));
    log.images.push_back({s.images[i],
                          std::llround(t * 1e9),
                          {route + "/rgb/" + num + ".png", "recorder/images/" + std::string(rnum) + ".png"}});

    // Recorder frame: FrameStart, (EventAdd of the hero once), FrameCounter, Position, FrameEnd.
    std::string p;
    put(p, static_cast<std::uint64_t>(kCarlaFrame0 + static_cast<std::int64_t>(i)));
    put(p, 1.0 / o.rate_hz);
    put(p, t);
    packet(rec, 0, p);
    if (i == 0) {
      std::string ev;
      put(ev, static_cast<std::uint16_t>(1));
      put(ev, kHero);
      put(ev, static_cast<std::uint8_t>(1));  // vehicle
      for (int k = 0; k < 6; ++k) put(ev, 0.0f);
      put(ev, static_cast<std::uint32_t>(124));
      ev += fstring("vehicle.lincoln.mkz_2017");
      put(ev, static_cast<std::uint16_t>(1));
      put(ev, static_cast<std::uint8_t>(5));  // string attribute
      ev += fstring("role_name") + fstring("hero");
      packet(rec, 2, ev);
    }
    std::string fc;
    put(fc, static_cast<std::uint64_t>(i));
    packet(rec, 15, fc);
    std::string pos;
    put(pos, static_cast<std::uint16_t>(1));
    put(pos, kHero);
    const Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(x.R));  // dgkit -> CARLA: (r, -p, -y)
    for (double v :
         {pc.x() * 100, pc.y() * 100, pc.z() * 100, rpy.x() * kRad2Deg, -rpy.y() * kRad2Deg, -rpy.z() * kRad2Deg})
      put(pos, static_cast<float>(v));
    packet(rec, 6, pos);
    packet(rec, 1, {});
  }
  log.files.emplace_back("recorder/" + route + ".log", rec);
}

}  // namespace

std::string_view to_string(RawFormat f) {
  switch (f) {
    case RawFormat::kKitti: return "kitti";
    case RawFormat::kRobotCar: return "robotcar";
    case RawFormat::kCarla: return "carla";
  }
  return "?";
}

RawFormat format_for_style(std::string_view style) {
  if (style == "robotcar" || style.starts_with("robotcar-")) return RawFormat::kRobotCar;
  if (style == "kitti") return RawFormat::kKitti;
  return RawFormat::kCarla;
}

std::string NoiseOptions::check() const {
  for (double v : {pos_white_m, pos_bias_m, att_white_rad, yaw_bias_rad, vel_white_mps, vo_scale_sigma,
                   vo_trans_sigma_m, vo_rot_sigma_rad})
    if (!(v >= 0 && v < 10)) return "sigma = " + g(v) + ": every sigma must be in [0, 10)";
  if (!(pos_bias_tau_s > 0)) return "pos_bias_tau_s = " + g(pos_bias_tau_s) + ": must be > 0";
  return {};
}

std::string LogOptions::check(const Drive& d) const {
  if (frames < 2) return "frames = " + std::to_string(frames) + ": at least 2 frames";
  if (d.states.empty() || !(d.step_s > 0)) return "the drive has no states";
  const double step_hz = 1.0 / d.step_s;
  if (!(rate_hz > 0) || ratio(step_hz, rate_hz) == 0)
    return "rate_hz = " + g(rate_hz) + ": " + g(rate_hz) + " Hz does not divide the " + g(step_hz) +
           " Hz integration rate (use e.g. 10, 16, 20, 25, 40, 50)";
  if (format == RawFormat::kRobotCar && ratio(step_hz, ins_rate_hz) == 0)
    return "INS rate " + g(ins_rate_hz) + " Hz does not divide the integration rate";
  const Schedule s = schedule(d, *this);
  if (*s.all.rbegin() >= d.states.size())
    return "the drive (" + std::to_string(d.states.size()) + " steps) is shorter than the log needs";
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0))
    return "camera: size and focal lengths must be positive";
  if (format == RawFormat::kRobotCar && (camera.width % 2 || camera.height % 2))
    return "camera = " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
           ": the RobotCar Bayer mosaic needs an even width and height";
  if (!name.empty() && !text::is_safe_name(name)) return "name = '" + name + "': not a safe name ([A-Za-z0-9_.+-])";
  if (format == RawFormat::kKitti && !name.empty() &&
      (name.size() != 4 || name.find_first_not_of("0123456789") != std::string::npos))
    return "name = '" + name + "': a KITTI drive number has 4 digits";
  if (!text::is_safe_name(map_name)) return "map name '" + map_name + "' is not a safe name";
  if (std::string e = noise.check(); !e.empty()) return "noise." + e;
  return {};
}

RawLog make_raw_log(const Drive& d, const LogOptions& o) {
  if (const std::string e = o.check(d); !e.empty()) throw UsageError(e);
  const Schedule s = schedule(d, o);
  const std::int64_t start = o.start_ns >= 0 ? o.start_ns : default_start(o.format);
  RawLog log;
  switch (o.format) {
    case RawFormat::kKitti: kitti(d, o, s, start, log); break;
    case RawFormat::kRobotCar: robotcar(d, o, s, start, log); break;
    case RawFormat::kCarla: carla(d, o, s, log); break;
  }
  const std::int64_t gt_start = o.format == RawFormat::kCarla ? 0 : start;
  log.files.emplace_back("ground_truth.csv", ground_truth_csv(d, s, o, gt_start));
  log.files.emplace_back("ground_truth.tum", ground_truth_tum(d, s, gt_start));
  log.gt_rows = static_cast<std::int64_t>(s.all.size());
  return log;
}

}  // namespace dgkit::synth
