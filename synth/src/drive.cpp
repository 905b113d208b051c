// The vehicle of dgsynth (drive.hpp): controllers and the kinematic bicycle model, driving the
// reference path of drive_path.cpp (routes, lane offset, speed profile).
#include "dgkit/synth/drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dgkit/core/error.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/core/text.hpp"
#include "drive_path.hpp"
#include "traffic_sim.hpp"

namespace dgkit::synth {

namespace {

using detail::RefPath;
using map::Vec2;

std::string field_rule(const char* field, double v, const char* rule) {
  return std::string(field) + " = " + text::format_double(v) + ": " + rule;
}

// Where along the path the vehicle at (x, y) is: the nearest sample in a window ahead of the
// last one, near.
std::size_t nearest_sample(const RefPath& rp, double x, double y, std::size_t near) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t lo = near >= 20 ? near - 20 : 0, hi = std::min(rp.p.size(), near + 60);
  for (std::size_t i = lo; i < hi; ++i) {
    const double dd = std::hypot(rp.p[i].x - x, rp.p[i].y - y);
    if (dd < best) best = dd, near = i;
  }
  return near;
}

// The stops ahead: the next one, the end of the one being held, where the last held one was.
struct Stops {
  std::size_t next = 0;
  double hold_until = -1.0;
  double resume_s = 0.0;
};

// The speed to drive at arc, moving at v with steering steer: the profile's minimum over the
// look-ahead, the current steering's curvature limit, and braking to rest 1 m before the next
// stop (the look-ahead never passes it).
double target_speed(const RefPath& rp, const VehicleParams& vp, const Stops& st, double arc, double v, double steer) {
  const bool final_stop = st.next + 1 >= rp.stops.size() && st.next < rp.stops.size() && rp.s.back() - arc < 4.0;
  double vref = final_stop ? 0.0 : vp.cruise_speed;
  const double look = 0.5 * v + 1.0;
  const double from = std::max(arc, st.resume_s);  // past a stop just held: its zero is behind
  for (double ds = 0.5; ds <= look + 0.5 + 1e-9; ds += 0.5) vref = std::min(vref, detail::profile_at(rp, from + ds));
  vref = std::min(vref, std::sqrt(vp.max_lateral_accel * vp.wheelbase_m / std::max(std::abs(std::tan(steer)), 1e-9)));
  if (st.next < rp.stops.size()) {
    const double to_stop = rp.s[rp.stops[st.next]] - arc - 1.0;
    vref = std::min(vref, std::sqrt(2.0 * 0.8 * vp.max_decel * std::max(to_stop, 0.0)));
  }
  return std::max(vref, 0.0);
}

// Longitudinal control at time t: follow the profile a little ahead; stops are held for
// stop_duration_s. Never backwards.
double accel(const RefPath& rp, const DriveOptions& o, Stops& st, double t, double dt, double arc, double v,
             double steer) {
  const VehicleParams& vp = o.vehicle;
  double a;
  while (st.next < rp.stops.size() && rp.s[rp.stops[st.next]] < arc - 3.0 && t > st.hold_until) ++st.next;
  const bool at_stop = st.next < rp.stops.size() && std::abs(rp.s[rp.stops[st.next]] - arc) < 4.0 && v < 0.3;
  if (st.hold_until >= 0 && t < st.hold_until) {
    a = -v / dt;
  } else if (at_stop && st.hold_until < 0) {
    st.hold_until = t + o.stop_duration_s;
    a = -v / dt;
  } else {
    if (st.hold_until >= 0 && t >= st.hold_until) {
      st.hold_until = -1.0;
      st.resume_s = rp.s[rp.stops[st.next]];
      ++st.next;
    }
    a = std::clamp(2.0 * (target_speed(rp, vp, st, arc, v, steer) - v), -vp.max_decel, vp.max_accel);
  }
  return std::max(a, -v / dt);
}

// Lateral control: the steering after one step of pure pursuit of the lane centre shifted by
// lat (the lane-keeping noise), rate-limited.
double pursue(const RefPath& rp, const VehicleParams& vp, const VehicleState& s, double yaw, double v, double arc,
              double lat, double steer, double dt) {
  const double ld = std::clamp(2.0 + 0.6 * v, 3.0, 15.0);
  const Vec2 target = detail::point_at(rp, arc + ld, lat);
  const double alpha = wrap_angle(std::atan2(target.y - s.y, target.x - s.x) - yaw);
  const double want =
      std::clamp(std::atan(2.0 * vp.wheelbase_m * std::sin(alpha) / ld), -vp.max_steer_rad, vp.max_steer_rad);
  return steer + std::clamp(want - steer, -vp.max_steer_rate * dt, vp.max_steer_rate * dt);
}

// Integrates the bicycle model over [t, t + dt).
// Exact arc: chord 2 v sin(h) / omega = v dt sin(h) / h along the mean heading yaw + h,
// h = omega dt / 2 (sin(h)/h by its series near 0: no cancellation for tiny yaw rates).
void integrate(VehicleState& s, double& yaw, double& v, double omega, double a, double dt) {
  const double h = 0.5 * omega * dt;
  const double chord = v * dt * (std::abs(h) < 1e-5 ? 1.0 - h * h / 6.0 : std::sin(h) / h);
  s.x += chord * std::cos(yaw + h);
  s.y += chord * std::sin(yaw + h);
  yaw += omega * dt;
  v = std::max(0.0, v + a * dt);
}

}  // namespace

std::string VehicleParams::check() const {
  if (!(wheelbase_m > 0.5 && wheelbase_m < 10)) return field_rule("wheelbase_m", wheelbase_m, "must be in (0.5, 10) m");
  if (!(max_steer_rad > 0 && max_steer_rad < 1.2))
    return field_rule("max_steer_rad", max_steer_rad, "must be in (0, 1.2) rad");
  if (!(max_steer_rate > 0)) return field_rule("max_steer_rate", max_steer_rate, "must be > 0");
  if (!(max_accel > 0 && max_decel > 0))
    return field_rule("max_accel/max_decel", std::min(max_accel, max_decel), "must be > 0");
  if (!(max_lateral_accel > 0)) return field_rule("max_lateral_accel", max_lateral_accel, "must be > 0");
  if (!(cruise_speed > 0 && cruise_speed <= 40))
    return field_rule("cruise_speed", cruise_speed, "must be in (0, 40] m/s");
  return {};
}

std::string DriveOptions::check() const {
  if (!(duration_s > 0 && duration_s <= 36000)) return field_rule("duration_s", duration_s, "must be in (0, 36000] s");
  if (!(start_speed >= 0 && start_speed <= 40)) return field_rule("start_speed", start_speed, "must be in [0, 40] m/s");
  if (!(step_hz >= 10 && step_hz <= 10000)) return field_rule("step_hz", step_hz, "must be in [10, 10000]");
  if (!(lateral_noise_m >= 0 && lateral_noise_m < 2))
    return field_rule("lateral_noise_m", lateral_noise_m, "must be in [0, 2) m");
  if (!(lateral_noise_tau_s > 0)) return field_rule("lateral_noise_tau_s", lateral_noise_tau_s, "must be > 0");
  if (!(stop_probability >= 0 && stop_probability <= 1))
    return field_rule("stop_probability", stop_probability, "must be in [0, 1]");
  if (!(stop_duration_s >= 0)) return field_rule("stop_duration_s", stop_duration_s, "must be >= 0");
  if (std::string e = vehicle.check(); !e.empty()) return "vehicle." + e;
  if (std::string e = traffic.check(); !e.empty()) return "traffic." + e;
  return {};
}

Drive simulate_drive(const map::RoadGraph& g, const DriveOptions& o) {
  throw_if_invalid(o.check());
  detail::Rng rng(o.seed);
  const VehicleParams& vp = o.vehicle;
  const detail::RoutePlan plan = detail::plan_route(g, o, rng, vp.cruise_speed * o.duration_s + 60.0);
  const RefPath rp = detail::build_path(g, plan, o, rng);

  Drive d;
  d.step_s = 1.0 / o.step_hz;
  d.route = rp.p;
  d.route_speed = rp.vmax;
  d.route_legs = plan.legs;
  d.stops = static_cast<std::int64_t>(rp.stops.size());
  const double dt = d.step_s;
  const std::size_t steps = static_cast<std::size_t>(std::ceil(o.duration_s * o.step_hz - 1e-9)) + 1;
  d.states.reserve(steps);

  // Start on the path, heading along it, at rest or at the start speed (within the profile).
  VehicleState s;
  s.x = rp.p[0].x;
  s.y = rp.p[0].y;
  const Vec2 ahead = detail::point_at(rp, 2.0, 0.0);
  double yaw = std::atan2(ahead.y - s.y, ahead.x - s.x);  // unwrapped
  double v = std::min(o.start_speed, rp.vmax[0]), steer = 0.0, lat_noise = 0.0, pitch = 0.0, roll = 0.0;
  std::size_t near = 0;
  Stops stops;
  const double ou_a = std::exp(-dt / o.lateral_noise_tau_s);
  const double ou_b = o.lateral_noise_m * std::sqrt(1.0 - ou_a * ou_a);
  const double lp = 1.0 - std::exp(-dt / 0.3);  // body pitch/roll low-pass
  std::optional<detail::TrafficSim> traffic;
  if (o.traffic.any()) traffic.emplace(rp, o);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    near = nearest_sample(rp, s.x, s.y, near);
    const double arc = rp.s[near];
    double a = accel(rp, o, stops, t, dt, arc, v, steer);
    if (traffic) {
      a = std::max(std::min(a, traffic->ego_limit(t, arc, v)), -v / dt);
      traffic->step(k, t, dt, arc);
    }
    lat_noise = ou_a * lat_noise + ou_b * rng.normal();
    steer = pursue(rp, vp, s, yaw, v, arc, lat_noise, steer, dt);
    const double omega = v * std::tan(steer) / vp.wheelbase_m;
    // Body attitude from the accelerations (small angles, low-passed).
    pitch += lp * (-vp.pitch_per_accel * a - pitch);
    roll += lp * (vp.roll_per_lateral_accel * v * omega - roll);

    s.t = t;
    s.yaw = wrap_angle(yaw);
    s.pitch = pitch;
    s.roll = roll;
    s.speed = v;
    s.accel = a;
    s.steer = steer;
    s.yaw_rate = omega;
    d.states.push_back(s);
    integrate(s, yaw, v, omega, a, dt);
  }
  if (traffic) {
    d.traffic = std::move(traffic->traffic());
    d.scene = std::move(traffic->scene());
  }
  return d;
}

VehicleState state_at(const Drive& d, double t) {
  if (d.states.empty()) return {};
  if (t <= 0) return d.states.front();
  const double f = t / d.step_s;
  const std::size_t a = static_cast<std::size_t>(std::floor(f));
  if (a + 1 >= d.states.size()) return d.states.back();
  const double w = f - static_cast<double>(a);
  const VehicleState &p = d.states[a], &q = d.states[a + 1];
  if (w < 1e-12) return p;
  VehicleState r = p;
  r.t = t;
  r.x = p.x + w * (q.x - p.x);
  r.y = p.y + w * (q.y - p.y);
  r.z = p.z + w * (q.z - p.z);
  r.yaw = wrap_angle(p.yaw + w * wrap_angle(q.yaw - p.yaw));
  r.pitch = p.pitch + w * (q.pitch - p.pitch);
  r.roll = p.roll + w * (q.roll - p.roll);
  r.speed = p.speed + w * (q.speed - p.speed);
  return r;
}

}  // namespace dgkit::synth
