// One integration step of the other vehicles (traffic_sim.hpp): who follows whom, the
// Intelligent Driver Model towards leaders, lights and stops, and the recorded states.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dgkit/core/pose.hpp"
#include "traffic_sim.hpp"

namespace dgkit::synth::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSceneRange = 150.0;  // m: lights and leads farther ahead are not the ego's scene
constexpr double kTurnSpeed = 5.0;     // m/s: a lead turning off the route slows to this
constexpr double kTurnBlendM = 6.0;    // m past the junction over which it turns onto the other road
constexpr double kTurnGoneM = 40.0;    // m past the junction where it has left

}  // namespace

// The gap from the vehicle's front to the stop line of the nearest light ahead of it, when it
// stops for that light's phase at t; +inf otherwise.
double TrafficSim::light_gap(const Vehicle& v, double t, std::size_t& which) const {
  const auto& L = out_.lights;
  if (L.empty()) return kInf;
  double gap = kInf;
  if (v.kind == ActorKind::kLead) {
    const double front = v.s + v.length / 2.0;
    for (std::size_t i = 0; i < L.size() && !std::isfinite(gap); ++i)
      if (L[i].stop_s >= front - 0.5) gap = L[i].stop_s - front, which = i;
  } else {  // oncoming: their stop line is on the far side of the junction
    const double front = v.s - v.length / 2.0;
    for (std::size_t i = L.size(); i-- > 0 && !std::isfinite(gap);) {
      const double line = L[i].junction_s + opts_.stop_line_m;
      if (line <= front + 0.5) gap = front - line, which = i;
    }
  }
  if (!std::isfinite(gap) || !stops_for(L[which].phase_at(t), gap, v.v, opts_.idm)) return kInf;
  return gap;
}

// The speed it wants: its own, the curves ahead of it, slowing for the turn off the route.
double TrafficSim::desired_speed(const Vehicle& v) const {
  const double dir = v.kind == ActorKind::kLead ? 1.0 : -1.0;
  double v0 = v.v0;
  for (double ds = 0.0; ds <= 0.5 * v.v + 1.0; ds += 1.0) v0 = std::min(v0, sample_at(rp_, vprof_, v.s + dir * ds));
  if (v.turn >= 0) {
    const double to_turn = rp_.s[rp_.junctions[static_cast<std::size_t>(v.turn)].sample] - v.s;
    v0 = std::min(v0, std::sqrt(kTurnSpeed * kTurnSpeed + 2.0 * opts_.idm.comfort_decel * std::max(0.0, to_turn)));
  }
  return v0;
}

double TrafficSim::accel_of(std::size_t i, double t, const std::vector<int>& leader) const {
  const Vehicle& me = veh_[i];
  if (me.hold_until >= 0 && t < me.hold_until) return -opts_.idm.max_brake;
  const double v0 = desired_speed(me), u = u_of(me);
  double gap = kInf, vl = 0.0;
  if (leader[i] >= 0) {
    const Vehicle& L = veh_[static_cast<std::size_t>(leader[i])];
    gap = (u_of(L) - L.length / 2.0) - (u + me.length / 2.0);
    vl = L.v;
  }
  double a = idm_accel(opts_.idm, me.v, v0, gap, vl);
  std::size_t which = 0;
  if (const double g = light_gap(me, t, which); std::isfinite(g))
    a = std::min(a, idm_accel(opts_.idm, me.v, v0, std::max(g, 0.0), 0.0));
  if (me.stop_u >= 0) a = std::min(a, idm_accel(opts_.idm, me.v, v0, me.stop_u - (u + me.length / 2.0), 0.0));
  return a;
}

// Each vehicle's leader (index, -1: none): the next one ahead in its own lane and direction.
std::vector<int> TrafficSim::leaders() const {
  std::vector<int> out(veh_.size(), -1);
  std::vector<std::size_t> order;
  for (ActorKind kind : {ActorKind::kLead, ActorKind::kOncoming}) {
    order.clear();
    for (std::size_t i = 0; i < veh_.size(); ++i) {
      const Vehicle& v = veh_[i];
      const bool turned = v.turn >= 0 && v.s > rp_.s[rp_.junctions[static_cast<std::size_t>(v.turn)].sample];
      if (v.kind == kind && !v.gone && !turned) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return u_of(veh_[a]) < u_of(veh_[b]); });
    for (std::size_t k = 0; k + 1 < order.size(); ++k) out[order[k]] = static_cast<int>(order[k + 1]);
  }
  return out;
}

// Random stops of lead vehicles: one begins after an exponential time of driving, ends lead_stop_s
// after the vehicle comes to rest.
void TrafficSim::update_stops(Vehicle& v, double t, double dt) {
  if (v.kind != ActorKind::kLead) return;
  const double u = u_of(v);
  if (v.stop_u < 0) {
    if (v.v > 0.5) v.stop_next_s -= dt;
    if (v.stop_next_s <= 0 && v.v > 3.0)
      v.stop_u = u + v.length / 2.0 + v.v * v.v / (2.0 * opts_.idm.comfort_decel) + opts_.idm.min_gap_m + 1.0;
    return;
  }
  if (v.hold_until < 0 && v.v < 0.1 && v.stop_u - (u + v.length / 2.0) < opts_.idm.min_gap_m + 3.0)
    v.hold_until = t + opts_.lead_stop_s;
  if (v.hold_until >= 0 && t >= v.hold_until) {
    v.stop_u = v.hold_until = -1.0;
    v.stop_next_s =
        opts_.lead_stop_rate > 0 ? -std::log(std::max(1.0 - rng_.uniform(), 1e-300)) / opts_.lead_stop_rate : kInf;
  }
}

ActorState TrafficSim::state_of(const Vehicle& v) const {
  ActorState st;
  // Oncoming traffic shows only where the road has another lane (two-way): on a one-way stretch
  // of the route it is on another road.
  st.present = !v.gone && (v.kind == ActorKind::kLead || std::abs(sample_at(rp_, rp_.lane_off, v.s)) >= 0.5);
  st.s = v.s;
  st.speed = v.v;
  st.accel = v.a;
  if (v.kind == ActorKind::kOncoming) {
    const map::Vec2 p = point_at(rp_, v.s, -2.0 * sample_at(rp_, rp_.lane_off, v.s));
    st.x = p.x, st.y = p.y, st.yaw = wrap_angle(heading_at(rp_, v.s) + std::numbers::pi);
    return st;
  }
  const map::Vec2 p = point_at(rp_, v.s, 0.0);
  st.x = p.x, st.y = p.y, st.yaw = heading_at(rp_, v.s);
  if (v.turn < 0) return st;
  const RouteJunction& J = rp_.junctions[static_cast<std::size_t>(v.turn)];
  const double past = v.s - rp_.s[J.sample];
  if (past <= 0) return st;
  // Onto the other road: blend from the route to the lane of the exit over kTurnBlendM.
  const double w = std::min(1.0, past / kTurnBlendM);
  const map::Vec2 n{-J.exit_dir.y, J.exit_dir.x};
  const map::Vec2 q{J.node.x + past * J.exit_dir.x + J.exit_lane_m * n.x,
                    J.node.y + past * J.exit_dir.y + J.exit_lane_m * n.y};
  st.x = (1 - w) * st.x + w * q.x, st.y = (1 - w) * st.y + w * q.y;
  st.yaw = wrap_angle(st.yaw + w * wrap_angle(std::atan2(J.exit_dir.y, J.exit_dir.x) - st.yaw));
  return st;
}

int TrafficSim::lead_ahead(double front) const {
  int best = -1;
  double best_rear = kInf;
  for (std::size_t i = 0; i < veh_.size(); ++i) {
    const Vehicle& v = veh_[i];
    if (v.kind != ActorKind::kLead || v.gone) continue;
    if (v.turn >= 0 && v.s > rp_.s[rp_.junctions[static_cast<std::size_t>(v.turn)].sample]) continue;
    const double rear = v.s - v.length / 2.0;
    if (rear >= front - 0.5 && rear < best_rear) best_rear = rear, best = static_cast<int>(i);
  }
  return best;
}

SceneState TrafficSim::scene_of(double t, double ego_arc) const {
  SceneState sc;
  const double front = ego_arc + kEgoFront;
  for (std::size_t i = 0; i < out_.lights.size(); ++i)
    if (out_.lights[i].stop_s >= front - 1.0) {
      if (out_.lights[i].stop_s - front <= kSceneRange) {
        sc.light = static_cast<int>(i);
        sc.light_distance_m = out_.lights[i].stop_s - front;
        sc.light_phase = out_.lights[i].phase_at(t);
      }
      break;
    }
  if (const int l = lead_ahead(front); l >= 0) {
    const Vehicle& v = veh_[static_cast<std::size_t>(l)];
    const double gap = v.s - v.length / 2.0 - front;
    if (gap <= kSceneRange) sc.lead = l, sc.lead_gap_m = gap, sc.lead_speed = v.v;
  }
  return sc;
}

double TrafficSim::ego_limit(double t, double arc, double v) const {
  const double front = arc + kEgoFront;
  double a = kInf;
  if (const int l = lead_ahead(front); l >= 0) {
    const Vehicle& L = veh_[static_cast<std::size_t>(l)];
    a = idm_accel(opts_.idm, v, cruise_, L.s - L.length / 2.0 - front, L.v);
  }
  for (const TrafficLight& L : out_.lights)
    if (L.stop_s >= front - 0.5) {
      const double gap = L.stop_s - front;
      if (stops_for(L.phase_at(t), gap, v, opts_.idm))
        a = std::min(a, idm_accel(opts_.idm, v, cruise_, std::max(gap, 0.0), 0.0));
      break;
    }
  return a;
}

void TrafficSim::step(std::size_t k, double t, double dt, double ego_arc) {
  if (k % out_.every == 0) {
    for (std::size_t i = 0; i < veh_.size(); ++i) out_.vehicles[i].states.push_back(state_of(veh_[i]));
    scene_.push_back(scene_of(t, ego_arc));
  }
  const std::vector<int> lead = leaders();
  for (std::size_t i = 0; i < veh_.size(); ++i) veh_[i].a = veh_[i].gone ? 0.0 : accel_of(i, t, lead);
  const double end = rp_.s.back();
  for (Vehicle& v : veh_) {
    if (v.gone) continue;
    const double a = std::max(v.a, -v.v / dt);  // never backwards
    v.s += (v.kind == ActorKind::kLead ? 1.0 : -1.0) * (v.v * dt + 0.5 * a * dt * dt);
    v.v = std::max(0.0, v.v + a * dt);
    v.a = a;
    update_stops(v, t, dt);
    if (v.kind == ActorKind::kOncoming) {
      v.gone = v.s < 0.0;  // past the route's start
    } else if (v.turn >= 0) {
      v.gone = v.s - rp_.s[rp_.junctions[static_cast<std::size_t>(v.turn)].sample] > kTurnGoneM;
    }
    v.s = std::min(v.s, end);
  }
}

}  // namespace dgkit::synth::detail
