#pragma once
// Private to the drive (drive.cpp, traffic*.cpp): the other vehicles and the lights along the
// ego's reference path, stepped with the ego (traffic.hpp describes the behaviour).
#include <cstdint>
#include <vector>

#include "dgkit/synth/traffic.hpp"
#include "drive_path.hpp"

namespace dgkit::synth::detail {

inline constexpr double kEgoFront = 3.7;  // m from the ego's rear axle (its pose) to its front bumper

// Whether a vehicle whose front is gap metres before the stop line, at speed v, stops for the
// phase: never on green; on amber when it can stop with the comfortable deceleration; on red
// unless even the hardest braking cannot stop it before the line.
bool stops_for(LightPhase phase, double gap, double v, const IdmParams& p);

class TrafficSim {
 public:
  TrafficSim(const RefPath& rp, const DriveOptions& o);
  // The limit that traffic puts on the ego's acceleration at time t (rear axle at arc length
  // arc, speed v): the IDM towards the nearest lead vehicle and towards a light it stops for;
  // +inf when neither applies.
  double ego_limit(double t, double arc, double v) const;
  // Records the vehicles and the ego's scene at step k (time t) when k is a recorded step,
  // then moves every vehicle on by dt.
  void step(std::size_t k, double t, double dt, double ego_arc);
  Traffic& traffic() { return out_; }
  std::vector<SceneState>& scene() { return scene_; }

 private:
  struct Vehicle {
    ActorKind kind = ActorKind::kLead;
    double s = 0.0, v = 0.0, a = 0.0;  // arc length of its centre along the route, speed, acceleration
    double v0 = 10.0;                  // desired speed
    double length = 4.5;
    int turn = -1;             // index of the junction where it leaves the route, -1: none
    bool gone = false;         // left the road
    double stop_u = -1.0;      // a stop for a while: where (along its travel), -1: none
    double hold_until = -1.0;  // standing there until
    double stop_next_s = 0.0;  // its next random stop after this many seconds of driving
  };
  double u_of(const Vehicle& v) const;  // position along its own direction of travel
  double light_gap(const Vehicle& v, double t, std::size_t& which) const;
  double accel_of(std::size_t i, double t, const std::vector<int>& leader) const;
  double desired_speed(const Vehicle& v) const;
  int lead_ahead(double front) const;  // nearest lead in the ego's lane ahead of front, -1: none
  void update_stops(Vehicle& v, double t, double dt);
  std::vector<int> leaders() const;
  ActorState state_of(const Vehicle& v) const;
  SceneState scene_of(double t, double ego_arc) const;
  void spawn();

  const RefPath& rp_;
  TrafficOptions opts_;
  double cruise_ = 10.0;
  std::vector<double> vprof_;  // their speed profile along the route (both directions)
  std::vector<Vehicle> veh_;
  Traffic out_;
  std::vector<SceneState> scene_;
  Rng rng_;
};

}  // namespace dgkit::synth::detail
