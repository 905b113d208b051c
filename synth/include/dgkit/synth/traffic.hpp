#pragma once
// The traffic of dgsynth's world: what only the camera sees and what changes the ego's future.
//
// - Traffic lights at junctions of the route: a pole at the kerb of the ego's lane at the stop
//   line, a mast arm over the lane with a lamp head (red, amber, green) facing the ego, a stop
//   line across the lane, and a fixed phase cycle per light (green, amber, red, offset seeded).
//   The ego, lead vehicles and oncoming vehicles stop at the stop line on red, and on amber
//   when they can stop within their comfortable deceleration; they go on green.
// - Lead vehicles on the ego's route, ahead of it, driving their own speeds with the
//   Intelligent Driver Model (Treiber, Hennecke, Helbing 2000) behind each other, stopping for
//   lights and, at random, for a while (a parked car, a pedestrian); they turn off the route at
//   junctions. The ego follows the nearest one with the same model (so it brakes when the lead
//   brakes), besides its own speed profile. Brake lights show when they brake or stand.
// - Oncoming vehicles in the other lane of two-way roads, with the same model and lights.
//
// Their states are the generator's ground truth (traffic.csv and scene.csv, docs/dgsynth.md):
// they are not in the route map and not in the raw logs' pose streams.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/core/enum_table.hpp"
#include "dgkit/map/graph.hpp"

namespace dgkit::synth {

// Intelligent Driver Model: a = a_max [1 - (v/v0)^4 - (s*/s)^2], s* = s0 + v T + v dv / (2 sqrt(a_max b)).
struct IdmParams {
  double time_headway_s = 1.5;  // T
  double min_gap_m = 2.0;       // s0
  double max_accel = 1.5;       // a_max (m/s²)
  double comfort_decel = 2.0;   // b (m/s²)
  double max_brake = 8.0;       // the model's deceleration is limited to this (m/s²)
};
// The IDM acceleration of a vehicle at speed v with desired speed v0, gap s (m, bumper to
// bumper; +inf: free road) to a leader at speed v_lead.
double idm_accel(const IdmParams& p, double v, double v0, double gap, double v_lead);

struct TrafficOptions {
  double light_probability = 0.0;                      // chance that a junction of the route has a traffic light
  double green_s = 12.0, amber_s = 3.0, red_s = 12.0;  // the phase cycle (s)
  double stop_line_m = 8.0;                            // stop line this far before the junction's node
  double lead_per_km = 0.0;                            // lead vehicles per km of route ahead of the ego at the start
  double lead_speed_min = 0.5;         // their desired speed: a fraction of the cruise speed, uniform in
  double lead_speed_max = 0.95;        //   [min, max]
  double lead_turn_probability = 0.1;  // at each junction: the lead turns off the route
  double lead_stop_rate = 0.01;        // per second of driving: the lead stops for a while
  double lead_stop_s = 3.0;            // how long (s)
  double oncoming_per_km = 0.0;        // oncoming vehicles per km of two-way road
  IdmParams idm;
  // States are recorded at this rate (Hz; a divisor of the integration rate, e.g. the camera's);
  // 0: every integration step.
  double record_hz = 0.0;
  bool any() const { return light_probability > 0 || lead_per_km > 0 || oncoming_per_km > 0; }
  std::string check() const;  // empty when valid, else names the field and the rule
};

enum class LightPhase { kGreen, kAmber, kRed };
inline constexpr auto kLightPhaseNames = make_enum_table<LightPhase>(
    {{LightPhase::kGreen, "green"}, {LightPhase::kAmber, "amber"}, {LightPhase::kRed, "red"}});

// The light of one approach to a junction of the ego's route. A route that passes the same
// junction again meets the same lights: the same approach is the same light (its id, its cycle:
// a second entry with drawn = false, for that pass's stop line), the opposite approach shares
// its cycle, a crossing one turns green when it turns red.
struct TrafficLight {
  std::uint32_t id = 0;        // one per approach of a junction, whichever pass of the route
  bool drawn = true;           // false: a later pass of an approach already drawn (and written)
  std::uint32_t junction = 0;  // the junction's node in the road graph
  double stop_s = 0.0;         // arc length of the stop line along the ego's route (m)
  double junction_s = 0.0;     // arc length of the junction's node
  map::Vec2 stop{};            // the stop line's point on the ego's lane path (frame m)
  double heading = 0.0;        // direction of travel there (rad, ENU)
  double kerb_m = 0.0;         // lane path to the kerb on the ego's side (m, > 0)
  double lane_width_m = 3.5;
  bool kerb_left = false;  // the kerb is on the left of travel (left-hand traffic)
  double offset_s = 0.0;   // the cycle's phase at t = 0
  double green_s = 12.0, amber_s = 3.0, red_s = 12.0;
  LightPhase phase_at(double t) const;
};

enum class ActorKind { kLead, kOncoming };
inline constexpr auto kActorKindNames =
    make_enum_table<ActorKind>({{ActorKind::kLead, "lead"}, {ActorKind::kOncoming, "oncoming"}});

struct ActorState {
  bool present = false;  // on the road (a lead that turned off and left is not)
  double s = 0.0;        // arc length along the ego's route of its reference point
  double x = 0.0, y = 0.0, yaw = 0.0;
  double speed = 0.0, accel = 0.0;
};

// Another vehicle: its size and colour, and its state at every integration step of the drive.
struct Actor {
  std::uint32_t id = 0;
  ActorKind kind = ActorKind::kLead;
  double length_m = 4.5, width_m = 1.8, height_m = 1.5;
  std::uint32_t colour = 0;        // a palette index
  std::vector<ActorState> states;  // states[k]: at Drive::states[k * Traffic::every].t
};

struct Traffic {
  std::vector<TrafficLight> lights;  // in route order
  std::vector<Actor> vehicles;
  std::size_t every = 1;  // Actor::states and Drive::scene hold every `every`-th integration step
};

// What the ego faces at one integration step (scene.csv): the next light ahead whose stop line
// it has not passed, and the nearest lead vehicle ahead in its lane.
struct SceneState {
  int light = -1;                 // index into Traffic::lights, -1: none within 150 m
  double light_distance_m = 0.0;  // ego to the stop line along the route
  LightPhase light_phase = LightPhase::kGreen;
  int lead = -1;  // index into Traffic::vehicles, -1: none within 150 m
  double lead_gap_m = 0.0, lead_speed = 0.0;
};

}  // namespace dgkit::synth
