#pragma once
// The vehicle of dgsynth: routes on the road graph, a speed profile, lane keeping and a
// kinematic bicycle model, integrated at a fixed step. The result is the true trajectory
// (ground truth) that the raw-format writers (writers.hpp) log with each format's noise.
//
// Vehicle frame: the reference point is the centre of the rear axle on the ground, x forward,
// y left, z up; attitude as in core/pose.hpp (R = Rz(yaw) Ry(pitch) Rx(roll), yaw 0 = east,
// counter-clockwise; pitch positive = nose down; roll positive = left side up).
//
// Bicycle model (rear-axle reference), per step dt with speed v and steering angle δ held:
//   yaw_rate = v · tan(δ) / wheelbase
//   yaw(t+dt) = yaw + yaw_rate · dt, position along the exact circular arc (a straight line
//   when yaw_rate = 0), then v(t+dt) = v + a · dt with the commanded acceleration a.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/core/geodesy.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/synth/traffic.hpp"

namespace dgkit::synth {

struct VehicleParams {
  double wheelbase_m = 2.7;
  double max_steer_rad = 0.6;             // |δ| limit
  double max_steer_rate = 0.8;            // rad/s
  double max_accel = 1.5;                 // m/s², speeding up
  double max_decel = 2.5;                 // m/s², braking (profile and controller)
  double max_lateral_accel = 2.0;         // m/s²: the profile keeps v²·|κ| at or below this
  double cruise_speed = 10.0;             // m/s on straight roads
  double pitch_per_accel = 0.004;         // rad per m/s² (braking pitches the nose down)
  double roll_per_lateral_accel = 0.006;  // rad per m/s² (the body rolls out of the turn)
  std::string check() const;              // empty when valid, else names the field and the rule
};

struct DriveOptions {
  std::uint64_t seed = 1;
  double duration_s = 10.0;  // simulated time from the start
  // Speed at the start (m/s): 0 = at rest; above 0 the vehicle starts moving, at this speed or
  // the speed profile's at the start of the route, whichever is lower.
  double start_speed = 0.0;
  double step_hz = 400.0;   // integration rate; every log's sample times are on it
  bool drive_left = false;  // keep left (UK, RobotCar) instead of right
  // Lane: centre of the travel half of two-way roads (offset width/4 from the centre line),
  // the centre of one-way roads.
  double lateral_noise_m = 0.15;     // lane keeping: std of an Ornstein-Uhlenbeck lateral offset
  double lateral_noise_tau_s = 4.0;  // its time constant
  double stop_probability = 0.3;     // at each junction of the route (3+ roads meet)
  double stop_duration_s = 2.0;
  std::optional<map::Vec2> from, to;  // frame metres; default random graph nodes
  VehicleParams vehicle;
  TrafficOptions traffic;  // lights and other vehicles (traffic.hpp); none by default
  std::string check() const;
};

// True state at one integration step.
struct VehicleState {
  double t = 0.0;                             // s since the start
  double x = 0.0, y = 0.0, z = 0.0;           // m, frame (ENU of the world's origin)
  double yaw = 0.0, pitch = 0.0, roll = 0.0;  // rad
  double speed = 0.0;                         // m/s along the body x axis
  double accel = 0.0;                         // m/s², commanded during [t, t + dt)
  double steer = 0.0;                         // rad, δ held during [t, t + dt)
  double yaw_rate = 0.0;                      // rad/s during [t, t + dt): speed·tan(steer)/wheelbase
};

struct Drive {
  double step_s = 0.0;               // 1 / step_hz
  std::vector<VehicleState> states;  // states[k].t = k · step_s
  std::vector<map::Vec2> route;      // the lane-offset reference path followed (frame m)
  std::vector<double> route_speed;   // speed profile at each route point (m/s)
  std::int64_t route_legs = 0;       // shortest paths chained to cover the duration
  std::int64_t stops = 0;            // planned stops (junctions and the end)
  Traffic traffic;                   // lights and the other vehicles (states at every step)
  std::vector<SceneState> scene;     // scene[k]: what the ego faces at states[k * traffic.every]
};

// Drives graph routes for opts.duration_s: shortest paths between seeded random nodes (or
// from/to), chained until long enough. Throws DataError when the graph has no route of
// usable length, UsageError on invalid options. Deterministic for a given seed.
Drive simulate_drive(const map::RoadGraph& graph, const DriveOptions& opts);

// Linear interpolation of the state at time t (s) between integration steps (yaw by the
// shortest angle); clamps outside the drive.
VehicleState state_at(const Drive& drive, double t);

}  // namespace dgkit::synth
