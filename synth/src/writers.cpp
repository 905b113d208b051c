// Raw-format writers of dgsynth (writers.hpp), the shared part: number formatting, the log
// clock, true poses and GNSS/INS noise (writers_common.hpp), the sample schedule, the ground
// truth, the options' checks and make_raw_log(). One file per format: writers_kitti.cpp,
// writers_robotcar.cpp, writers_carla.cpp.
#include "dgkit/synth/writers.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "dgkit/core/error.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "writers_common.hpp"

namespace dgkit::synth {

namespace detail {

using Eigen::Matrix3d;
using Eigen::Vector3d;

std::string g(double v) { return text::format_double(v == 0.0 ? 0.0 : v); }  // no "-0"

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

Pose truth(const VehicleState& s) {
  return {Vector3d(s.x, s.y, s.z), quat_from_rpy(s.roll, s.pitch, s.yaw).toRotationMatrix(),
          s.speed * Vector3d(std::cos(s.yaw), std::sin(s.yaw), 0.0)};
}

Matrix3d small_rotation(const Vector3d& w) {
  const double a = w.norm();
  return a < 1e-15 ? Matrix3d::Identity() : Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

InsNoise::InsNoise(const NoiseOptions& o, std::uint64_t seed, std::uint64_t stream) : o_(o), rng_(seed, stream) {
  if (!o.enabled) return;
  for (int i = 0; i < 3; ++i) bias_[i] = sigma(i) * rng_.normal();
  yaw_bias_ = o.yaw_bias_rad * rng_.normal();
}

void InsNoise::apply(Pose& x, double dt) {
  if (!o_.enabled) return;
  const double phi = std::exp(-dt / o_.pos_bias_tau_s);
  for (int i = 0; i < 3; ++i) bias_[i] = phi * bias_[i] + sigma(i) * std::sqrt(1 - phi * phi) * rng_.normal();
  Vector3d white(rng_.normal(), rng_.normal(), 2.0 * rng_.normal());
  x.p += bias_ + o_.pos_white_m * white;
  const Vector3d dw(rng_.normal(), rng_.normal(), rng_.normal());
  x.R =
      Eigen::AngleAxisd(yaw_bias_, Vector3d::UnitZ()).toRotationMatrix() * x.R * small_rotation(o_.att_white_rad * dw);
  x.v += o_.vel_white_mps * Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
}

double InsNoise::imu_noise(double sigma_v) { return o_.enabled ? sigma_v * rng_.normal() : 0.0; }

Geo to_geo(const LocalFrame& f, const Pose& x) {
  Geo g;
  g.geo = f.reverse(x.p);
  const Matrix3d Et = f.enu_to_frame(g.geo).transpose();
  g.R_local = Et * x.R;
  g.rpy = rpy_from_quat(Eigen::Quaterniond(g.R_local));
  g.v_local = Et * x.v;
  return g;
}

std::int64_t t_ns_of(const Drive& d, std::size_t k, std::int64_t start) {
  return start + std::llround(static_cast<double>(k) * d.step_s * 1e9);
}

namespace {

// Default log clocks (UTC ns since the epoch).
constexpr std::int64_t kKittiStart = 1317034800LL * 1000000000LL;     // 2011-09-26 11:00:00
constexpr std::int64_t kRobotCarStart = 1418131262LL * 1000000000LL;  // 2014-12-09 13:21:02

std::string seconds_string(std::int64_t ns) {  // exact decimal seconds (TUM files)
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld.%09lld", static_cast<long long>(ns / 1000000000),
                static_cast<long long>(ns % 1000000000));
  return buf;
}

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

}  // namespace

}  // namespace detail

using detail::g;
using detail::ratio;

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
  const detail::Schedule s = detail::schedule(d, *this);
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
  const detail::Schedule s = detail::schedule(d, o);
  const std::int64_t start = o.start_ns >= 0 ? o.start_ns : detail::default_start(o.format);
  RawLog log;
  switch (o.format) {
    case RawFormat::kKitti: detail::write_kitti(d, o, s, start, log); break;
    case RawFormat::kRobotCar: detail::write_robotcar(d, o, s, start, log); break;
    case RawFormat::kCarla: detail::write_carla(d, o, s, log); break;
  }
  const std::int64_t gt_start = o.format == RawFormat::kCarla ? 0 : start;
  log.files.emplace_back("ground_truth.csv", detail::ground_truth_csv(d, s, o, gt_start));
  log.files.emplace_back("ground_truth.tum", detail::ground_truth_tum(d, s, gt_start));
  log.gt_rows = static_cast<std::int64_t>(s.all.size());
  if (!d.scene.empty()) {
    const std::string& input = log.inputs.front();
    log.files.emplace_back("scene.csv", detail::scene_csv(d, log, input.substr(input.find_last_of('/') + 1)));
    log.files.emplace_back("traffic.csv", detail::traffic_csv(d, log));
  }
  return log;
}

}  // namespace dgkit::synth
