// The lights and the other vehicles of dgsynth's world (traffic.hpp), stepped beside the ego
// along its reference path (traffic_sim.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "dgkit/core/text.hpp"
#include "traffic_sim.hpp"

namespace dgkit::synth {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string rule(const char* field, double v, const char* r) {
  return std::string(field) + " = " + text::format_double(v) + ": " + r;
}

}  // namespace

double idm_accel(const IdmParams& p, double v, double v0, double gap, double v_lead) {
  v0 = std::max(v0, 0.1);
  const double r = v / v0;
  double a = 1.0 - r * r * r * r;
  if (std::isfinite(gap)) {
    const double want =
        p.min_gap_m +
        std::max(0.0, v * p.time_headway_s + v * (v - v_lead) / (2.0 * std::sqrt(p.max_accel * p.comfort_decel)));
    const double q = want / std::max(gap, 0.05);
    a -= q * q;
  }
  return std::clamp(p.max_accel * a, -p.max_brake, p.max_accel);
}

std::string TrafficOptions::check() const {
  if (!(light_probability >= 0 && light_probability <= 1))
    return rule("light_probability", light_probability, "must be in [0, 1]");
  if (!(green_s > 0 && amber_s >= 0 && red_s > 0 && green_s + amber_s + red_s <= 600))
    return rule("green_s/amber_s/red_s", std::min({green_s, amber_s, red_s}),
                "must be > 0 (amber >= 0), a cycle <= 600 s");
  if (!(stop_line_m >= 0 && stop_line_m <= 50)) return rule("stop_line_m", stop_line_m, "must be in [0, 50] m");
  if (!(lead_per_km >= 0 && lead_per_km <= 100)) return rule("lead_per_km", lead_per_km, "must be in [0, 100]");
  if (!(oncoming_per_km >= 0 && oncoming_per_km <= 100))
    return rule("oncoming_per_km", oncoming_per_km, "must be in [0, 100]");
  if (!(lead_speed_min > 0 && lead_speed_min <= lead_speed_max && lead_speed_max <= 1.5))
    return rule("lead_speed_min", lead_speed_min, "must be in (0, lead_speed_max], lead_speed_max <= 1.5");
  if (!(lead_turn_probability >= 0 && lead_turn_probability <= 1))
    return rule("lead_turn_probability", lead_turn_probability, "must be in [0, 1]");
  if (!(lead_stop_rate >= 0 && lead_stop_rate <= 1))
    return rule("lead_stop_rate", lead_stop_rate, "must be in [0, 1] /s");
  if (!(lead_stop_s >= 0 && lead_stop_s <= 600)) return rule("lead_stop_s", lead_stop_s, "must be in [0, 600] s");
  if (!(record_hz >= 0)) return rule("record_hz", record_hz, "must be >= 0");
  const IdmParams& p = idm;
  if (!(p.time_headway_s > 0 && p.min_gap_m > 0 && p.max_accel > 0 && p.comfort_decel > 0 &&
        p.max_brake >= p.comfort_decel))
    return rule("idm", p.time_headway_s, "T, s0, a, b must be > 0 and max_brake >= b");
  return {};
}

LightPhase TrafficLight::phase_at(double t) const {
  const double cycle = green_s + amber_s + red_s;
  double x = std::fmod(t + offset_s, cycle);
  if (x < 0) x += cycle;
  if (x < green_s) return LightPhase::kGreen;
  return x < green_s + amber_s ? LightPhase::kAmber : LightPhase::kRed;
}

namespace detail {

bool stops_for(LightPhase phase, double gap, double v, const IdmParams& p) {
  if (gap < -0.5) return false;  // past the line
  switch (phase) {
    case LightPhase::kGreen: return false;
    case LightPhase::kAmber: return gap > v * v / (2.0 * p.comfort_decel);
    case LightPhase::kRed: return gap > v * v / (2.0 * p.max_brake) - 0.5;
  }
  return false;
}

namespace {

// The other traffic's speed profile: curves (both directions of travel) and the route's end.
std::vector<double> both_ways(const RefPath& rp, double decel) {
  std::vector<double> v = rp.vfree;
  for (std::size_t i = 1; i < v.size(); ++i)
    v[i] = std::min(v[i], std::sqrt(v[i - 1] * v[i - 1] + 2.0 * decel * (rp.s[i] - rp.s[i - 1])));
  return v;
}

// The light of route junction j at its stop line, with the cycle's options.
TrafficLight light_at(const RefPath& rp, const RouteJunction& j, const DriveOptions& o) {
  const TrafficOptions& t = o.traffic;
  TrafficLight l;
  l.junction = j.graph_node;
  l.junction_s = rp.s[j.sample];
  l.stop_s = l.junction_s - t.stop_line_m;
  l.stop = point_at(rp, l.stop_s, 0.0);
  l.heading = heading_at(rp, l.stop_s);
  const double off = std::abs(sample_at(rp, rp.lane_off, l.stop_s)), width = sample_at(rp, rp.width, l.stop_s);
  l.kerb_m = std::max(0.5, width / 2.0 - off);
  l.lane_width_m = off > 0.1 ? width / 2.0 : width;
  l.kerb_left = o.drive_left;
  l.green_s = t.green_s;
  l.amber_s = t.amber_s;
  l.red_s = t.red_s;
  return l;
}

// Every light of the route: a junction met again keeps the lights it had (module comment of
// TrafficLight); each new junction draws its cycle's offset.
std::vector<TrafficLight> place_lights(const RefPath& rp, const DriveOptions& o, Rng& rng) {
  std::vector<TrafficLight> out;
  std::uint32_t ids = 0;
  for (const RouteJunction& j : rp.junctions) {
    if (!j.light) continue;
    TrafficLight l = light_at(rp, j, o);
    const TrafficLight* first = nullptr;  // of this junction
    const TrafficLight* same = nullptr;   // of this junction and approach
    for (const TrafficLight& e : out) {
      if (e.junction != l.junction) continue;
      if (!first) first = &e;
      if (!same && std::cos(e.heading - l.heading) > std::cos(M_PI / 4)) same = &e;
    }
    const double cycle = l.green_s + l.amber_s + l.red_s;
    if (same) {
      l.id = same->id;
      l.drawn = false;
      l.offset_s = same->offset_s;
    } else {
      l.id = ++ids;
      l.offset_s = rng.uniform() * cycle;  // drawn for every new approach: one stream whatever the route
      if (first) {
        const bool crossing = std::abs(std::cos(first->heading - l.heading)) < std::cos(M_PI / 4);
        l.offset_s = first->offset_s - (crossing ? l.green_s + l.amber_s : 0.0);
      }
    }
    out.push_back(l);
  }
  return out;
}

double exponential(Rng& rng, double mean) { return -std::log(std::max(1.0 - rng.uniform(), 1e-300)) * mean; }

}  // namespace

TrafficSim::TrafficSim(const RefPath& rp, const DriveOptions& o)
    : rp_(rp), opts_(o.traffic), cruise_(o.vehicle.cruise_speed), rng_(o.seed, 0x7AFF1Cu) {
  out_.lights = place_lights(rp, o, rng_);
  if (opts_.record_hz > 0) {
    const double r = o.step_hz / opts_.record_hz;
    if (std::abs(r - std::round(r)) < 1e-9 && r >= 1) out_.every = static_cast<std::size_t>(std::llround(r));
  }
  vprof_ = both_ways(rp, o.vehicle.max_decel);
  spawn();
}

void TrafficSim::spawn() {
  const double end = rp_.s.back();
  const auto add = [&](ActorKind kind, double s, double v0) {
    Vehicle v;
    v.kind = kind;
    v.s = s;
    v.v0 = v0;
    v.v = std::min(v0, sample_at(rp_, vprof_, s));
    v.length = 4.0 + rng_.uniform();
    v.stop_next_s = opts_.lead_stop_rate > 0 ? exponential(rng_, 1.0 / opts_.lead_stop_rate) : kInf;
    Actor a;
    a.id = static_cast<std::uint32_t>(veh_.size() + 1);
    a.kind = kind;
    a.length_m = v.length;
    a.width_m = 1.75 + 0.15 * rng_.uniform();
    a.height_m = 1.4 + 0.2 * rng_.uniform();
    a.colour = static_cast<std::uint32_t>(rng_.below(8));
    if (kind == ActorKind::kLead)
      for (std::size_t j = 0; j < rp_.junctions.size(); ++j) {
        const RouteJunction& J = rp_.junctions[j];
        if (rp_.s[J.sample] < s + 5.0 || !J.has_exit) continue;
        if (rng_.uniform() < opts_.lead_turn_probability) {
          v.turn = static_cast<int>(j);
          break;
        }
      }
    veh_.push_back(v);
    out_.vehicles.push_back(a);
  };
  if (opts_.lead_per_km > 0)
    for (double s = kEgoFront + 15.0 + exponential(rng_, 1000.0 / opts_.lead_per_km); s < end - 30.0;
         s += std::max(12.0, exponential(rng_, 1000.0 / opts_.lead_per_km)))
      add(ActorKind::kLead, s,
          cruise_ * (opts_.lead_speed_min + (opts_.lead_speed_max - opts_.lead_speed_min) * rng_.uniform()));
  if (opts_.oncoming_per_km > 0)
    for (double s = 30.0 + exponential(rng_, 1000.0 / opts_.oncoming_per_km); s < end;
         s += std::max(15.0, exponential(rng_, 1000.0 / opts_.oncoming_per_km)))
      add(ActorKind::kOncoming, s, cruise_ * (0.7 + 0.3 * rng_.uniform()));
}

double TrafficSim::u_of(const Vehicle& v) const { return v.kind == ActorKind::kLead ? v.s : -v.s; }

}  // namespace detail

}  // namespace dgkit::synth
