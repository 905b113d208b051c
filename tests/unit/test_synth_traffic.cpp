// dgsynth's traffic (traffic.hpp): the Intelligent Driver Model against its formula worked out
// here, the light cycle, the ego stopping on red and going on green, following a lead vehicle
// that brakes and stops without touching it, oncoming traffic in the other lane that leaves the
// ego's drive unchanged, the lamps where the pinhole projects them, in the phase's colour, and
// a junction the route meets again with the lights it had.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dgkit/map/graph.hpp"
#include "dgkit/synth/drive.hpp"
#include "dgkit/synth/render.hpp"
#include "dgkit/synth/traffic_parts.hpp"

namespace dgkit::synth {
namespace {

constexpr double kStreetM = 2000.0, kSideEvery = 150.0, kWidth = 8.0;
constexpr double kFront = 3.7;  // the ego's front bumper ahead of its pose (rear axle)

// A straight two-way street along x (y = 0) from 0 to 2000 m, nodes every 30 m, with a side
// street going north every 150 m: every side street makes a junction of the route.
map::RoadGraph street() {
  map::RoadGraph g;
  map::Way main;
  main.osm_id = 1;
  main.cls = map::RoadClass::kResidential;
  main.width_m = kWidth;
  std::vector<std::uint32_t> at;
  for (double x = 0; x <= kStreetM + 1e-9; x += 30.0) at.push_back(g.add_node({x, 0.0}));
  main.nodes = at;
  g.add_way(main);
  for (std::size_t i = 5; i + 5 < at.size(); i += 5) {
    map::Way side;
    side.osm_id = static_cast<std::int64_t>(100 + i);
    side.cls = map::RoadClass::kResidential;
    side.width_m = kWidth;
    side.nodes = {at[i], g.add_node({g.nodes[at[i]].x, 40.0}), g.add_node({g.nodes[at[i]].x, 80.0})};
    g.add_way(side);
  }
  g.finalize();
  return g;
}

DriveOptions along_street() {
  DriveOptions o;
  o.seed = 7;
  o.duration_s = 150.0;
  o.step_hz = 100.0;
  o.lateral_noise_m = 0.0;
  o.stop_probability = 0.0;
  o.from = map::Vec2{0.0, 0.0};
  o.to = map::Vec2{kStreetM, 0.0};
  return o;
}

TEST(SynthTraffic, IdmIsItsFormula) {
  const IdmParams p;  // T 1.5 s, s0 2 m, a 1.5, b 2
  EXPECT_DOUBLE_EQ(idm_accel(p, 0.0, 10.0, std::numeric_limits<double>::infinity(), 0.0), 1.5);
  EXPECT_NEAR(idm_accel(p, 10.0, 10.0, std::numeric_limits<double>::infinity(), 0.0), 0.0, 1e-12);
  // Equilibrium behind a leader at the same 8 m/s: s = (s0 + v T) / sqrt(1 - (v/v0)^4).
  const double s_eq = (2.0 + 8.0 * 1.5) / std::sqrt(1.0 - std::pow(0.8, 4));
  EXPECT_NEAR(idm_accel(p, 8.0, 10.0, s_eq, 8.0), 0.0, 1e-12);
  // Closing on a standing car 20 m ahead at 10 m/s: s* = 2 + 15 + 100 / (2 sqrt(3)).
  const double s_star = 17.0 + 100.0 / (2.0 * std::sqrt(3.0));
  EXPECT_NEAR(idm_accel(p, 10.0, 10.0, 20.0, 0.0), -1.5 * (s_star / 20.0) * (s_star / 20.0), 1e-12);
  EXPECT_DOUBLE_EQ(idm_accel(p, 10.0, 10.0, 2.0, 0.0), -p.max_brake);  // limited
}

TEST(SynthTraffic, LightCycle) {
  TrafficLight l;
  l.green_s = 10, l.amber_s = 2, l.red_s = 8, l.offset_s = 0;
  EXPECT_EQ(l.phase_at(0.0), LightPhase::kGreen);
  EXPECT_EQ(l.phase_at(9.99), LightPhase::kGreen);
  EXPECT_EQ(l.phase_at(10.0), LightPhase::kAmber);
  EXPECT_EQ(l.phase_at(11.99), LightPhase::kAmber);
  EXPECT_EQ(l.phase_at(12.0), LightPhase::kRed);
  EXPECT_EQ(l.phase_at(19.99), LightPhase::kRed);
  EXPECT_EQ(l.phase_at(20.0), LightPhase::kGreen);
  EXPECT_EQ(l.phase_at(-0.5), LightPhase::kRed);
  l.offset_s = 5;
  EXPECT_EQ(l.phase_at(5.0), LightPhase::kAmber);
}

TEST(SynthTraffic, EgoStopsOnRedAndGoesOnGreen) {
  DriveOptions o = along_street();
  o.traffic.light_probability = 1.0;
  const Drive d = simulate_drive(street(), o);
  ASSERT_GE(d.traffic.lights.size(), 8u);
  int waited = 0;
  for (const TrafficLight& L : d.traffic.lights) {
    // The stop line stop_line_m before the junction's node (every 150 m along x).
    EXPECT_NEAR(L.stop.x + o.traffic.stop_line_m, kSideEvery * std::round(L.stop.x / kSideEvery), 0.05) << L.id;
    EXPECT_NEAR(L.junction_s - L.stop_s, o.traffic.stop_line_m, 1e-9);
    bool standing = false;
    for (std::size_t k = 1; k < d.states.size(); ++k) {
      const VehicleState &a = d.states[k - 1], &b = d.states[k];
      const double t = b.t;
      // Crossing the stop line: never on red (on this straight road it is never too late to stop).
      if (a.x + kFront < L.stop.x && b.x + kFront >= L.stop.x) {
        EXPECT_NE(L.phase_at(a.t), LightPhase::kRed) << L.id;
      }
      const double gap = L.stop.x - (b.x + kFront);
      // Waiting: (nearly) standing just before the line (the IDM's approach ends slowly).
      if (!standing && b.speed < 0.3 && gap > 0.5 && gap < 5.0) {
        standing = true;
        ++waited;
        EXPECT_NE(L.phase_at(t), LightPhase::kGreen) << "stopped on green at light " << L.id;
      }
      if (standing && b.speed > 0.6) {  // moving off: the light turned green
        EXPECT_EQ(L.phase_at(t), LightPhase::kGreen) << L.id;
        standing = false;
      }
    }
  }
  EXPECT_GE(waited, 2) << "a 150 s drive past 8+ lights waits at some";
}

// A route that comes back to a junction meets the same lights: the same approach is the same
// light (id, cycle, drawn once), the opposite approach shares its cycle, a crossing approach is
// never green with it. 8-minute drives on the Oxford map, seeds tried in order until one comes
// back along an approach it had taken.
TEST(SynthTraffic, AJunctionMetAgainKeepsItsLights) {
  const map::RoadGraph g = map::read_map(std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2",
                                         LocalFrame(FrameKind::kEnuWgs84, {51.7520, -1.2577, 0.0}));
  // Two lights whose stop lines are at one place facing one way: what the camera sees as one
  // light, whatever the ids and node indices dgsynth keeps.
  const auto same_place = [](const TrafficLight& a, const TrafficLight& b) {
    return std::hypot(a.stop.x - b.stop.x, a.stop.y - b.stop.y) < 2.0 &&
           std::cos(a.heading - b.heading) > std::cos(std::numbers::pi / 4);
  };
  int revisits = 0, pairs = 0;
  for (std::uint64_t seed = 1; seed <= 30 && revisits == 0; ++seed) {
    DriveOptions o;
    o.seed = seed;
    o.duration_s = 480.0;
    o.traffic.light_probability = 0.5;
    const Drive d = simulate_drive(g, o);
    const auto& L = d.traffic.lights;
    for (std::size_t i = 0; i < L.size(); ++i)
      for (std::size_t k = i + 1; k < L.size(); ++k) {
        if (L[i].junction != L[k].junction) {
          EXPECT_FALSE(same_place(L[i], L[k])) << "seed " << seed << ": two junctions' lights at one stop line";
          continue;
        }
        ++pairs;
        const double c = std::cos(L[i].heading - L[k].heading);
        if (c > std::cos(std::numbers::pi / 4)) {  // the same approach
          ++revisits;
          EXPECT_TRUE(same_place(L[i], L[k])) << "seed " << seed;
          EXPECT_EQ(L[i].id, L[k].id) << "seed " << seed;
          EXPECT_NE(L[i].drawn, L[k].drawn) << "seed " << seed;
        } else {
          EXPECT_NE(L[i].id, L[k].id) << "seed " << seed;
        }
        for (double t = 0; t < o.duration_s; t += 0.5) {
          const LightPhase a = L[i].phase_at(t), b = L[k].phase_at(t);
          if (c > std::cos(std::numbers::pi / 4) || c < -std::cos(std::numbers::pi / 4))
            ASSERT_EQ(a, b) << "seed " << seed << " lights " << L[i].id << ", " << L[k].id << " at t " << t;
          else
            ASSERT_FALSE(a == LightPhase::kGreen && b == LightPhase::kGreen) << "seed " << seed << " at t " << t;
        }
      }
    for (std::size_t i = 0; i < L.size(); ++i) {  // one drawn light per id
      int drawn = 0;
      for (const TrafficLight& l : L) drawn += l.id == L[i].id && l.drawn;
      EXPECT_EQ(drawn, 1) << "seed " << seed << " light " << L[i].id;
    }
  }
  EXPECT_GT(revisits, 0) << "no drive of seeds 1-30 came back along an approach it had taken";
  EXPECT_GT(pairs, revisits);
}

TEST(SynthTraffic, FollowsALeadThatStopsWithoutTouchingIt) {
  DriveOptions o = along_street();
  o.traffic.lead_per_km = 12.0;
  o.traffic.lead_turn_probability = 0.0;
  o.traffic.lead_stop_rate = 0.05;
  o.traffic.lead_speed_min = o.traffic.lead_speed_max = 0.6;
  const Drive d = simulate_drive(street(), o);
  ASSERT_FALSE(d.traffic.vehicles.empty());
  double min_gap = 1e9;
  int stood_behind = 0;
  bool behind_stopped = false;
  for (std::size_t k = 0; k < d.states.size(); ++k) {
    const VehicleState& e = d.states[k];
    bool now = false;
    for (const Actor& a : d.traffic.vehicles) {
      const ActorState& s = a.states[k];
      const double gap = (s.x - a.length_m / 2) - (e.x + kFront);
      if (!s.present || s.x < e.x) continue;  // behind the ego
      min_gap = std::min(min_gap, gap);
      now = now || (s.speed < 0.05 && e.speed < 0.05 && gap < 8.0);
    }
    if (now && !behind_stopped) ++stood_behind;
    behind_stopped = now;
    EXPECT_LE(e.speed, o.vehicle.cruise_speed + 1e-9);
  }
  EXPECT_GT(min_gap, 1.0) << "bumper to bumper";
  EXPECT_GE(stood_behind, 1) << "the ego stood behind a stopped lead at least once";
  // Behind a lead at 6 m/s the ego does not keep its 10 m/s cruise: the lead sets the pace.
  EXPECT_LT(d.states.back().x, 0.8 * o.vehicle.cruise_speed * o.duration_s);
}

TEST(SynthTraffic, OncomingTrafficIsInTheOtherLaneAndLeavesTheDriveAlone) {
  DriveOptions o = along_street();
  const Drive plain = simulate_drive(street(), o);
  o.traffic.oncoming_per_km = 10.0;
  const Drive d = simulate_drive(street(), o);
  ASSERT_FALSE(d.traffic.vehicles.empty());
  ASSERT_EQ(plain.states.size(), d.states.size());
  for (std::size_t k = 0; k < d.states.size(); ++k) {
    ASSERT_EQ(d.states[k].x, plain.states[k].x) << k;
    ASSERT_EQ(d.states[k].speed, plain.states[k].speed) << k;
  }
  int seen = 0;
  for (const Actor& a : d.traffic.vehicles) {
    EXPECT_EQ(a.kind, ActorKind::kOncoming);
    for (const ActorState& s : a.states) {
      if (!s.present || s.x < 50 || s.x > kStreetM - 50) continue;
      ++seen;
      EXPECT_NEAR(s.y, kWidth / 4, 0.05) << "the left lane of an eastbound ego that keeps right";
      EXPECT_NEAR(std::abs(s.yaw), std::numbers::pi, 1e-3);
    }
  }
  EXPECT_GT(seen, 1000);
}

TEST(SynthTraffic, NoTrafficLeavesTheDriveAsItWas) {
  DriveOptions o = along_street();
  o.stop_probability = 0.5;  // the random stops draw from the drive's stream
  const Drive a = simulate_drive(street(), o);
  o.traffic.light_probability = 1e-12;  // lights drawn from their own stream: none placed
  const Drive b = simulate_drive(street(), o);
  EXPECT_TRUE(b.traffic.lights.empty());
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t k = 0; k < a.states.size(); ++k) ASSERT_EQ(a.states[k].x, b.states[k].x) << k;
  EXPECT_TRUE(a.scene.empty());
  EXPECT_EQ(b.scene.size(), b.states.size());
}

// A lamp head 19.795 m ahead of a level camera 1.5 m high (f 200 px, principal point
// (159.5, 119.5)): its lamp at height z is seen at row cy - f (z - 1.5) / X.
TEST(SynthTraffic, LampsWherePinholeProjectsThemInThePhaseColour) {
  map::RoadGraph g;
  map::Way w;
  w.width_m = 8.0;
  w.cls = map::RoadClass::kResidential;
  w.nodes = {g.add_node({-100, 0}), g.add_node({300, 0})};
  g.add_way(w);
  g.finalize();
  const auto world = World::from_parts(std::move(g), {}, {});
  Style s = style("ClearNoon");
  s.noise_sigma = 0, s.rain = 0, s.fog_density = 0;
  const CameraModel cam{320, 240, 200.0, 200.0, 159.5, 119.5};
  const CameraPose pose = camera_pose({0, 0, 0}, 0.0, 0.0, 0.0, CameraMount{0.0, 0.0, 1.5, 0.0});
  Traffic tr;
  TrafficLight L;
  L.stop = {20.0, 0.0};
  L.kerb_m = 2.0;
  L.green_s = 10, L.amber_s = 2, L.red_s = 8;
  tr.lights.push_back(L);
  const double X = 20.0 - (0.35 / 2 + 0.03);
  const auto row = [&](double z) { return static_cast<int>(std::lround(119.5 - 200.0 * (z - 1.5) / X)); };
  const cv::Mat green = render(*world, pose, cam, s, 1, traffic_parts(tr, 0, 1.0), {});
  const cv::Mat red = render(*world, pose, cam, s, 1, traffic_parts(tr, 0, 15.0), {});
  const cv::Mat none = render(*world, pose, cam, s, 1, {}, {});
  const auto bgr = [](const cv::Mat& m, int v) { return m.at<cv::Vec3b>(v, 160); };
  const int v_red = row(4.7 + 0.45), v_green = row(4.7 - 0.45);
  EXPECT_GT(bgr(red, v_red)[2], 200);
  EXPECT_LT(bgr(red, v_red)[1], 100);
  EXPECT_LT(bgr(red, v_green)[1], 60) << "the green lamp is off on red";
  EXPECT_GT(bgr(green, v_green)[1], 200);
  EXPECT_LT(bgr(green, v_red)[2], 60) << "the red lamp is off on green";
  // Without the light the sky is there; two pixels above the head, the sky in every image.
  EXPECT_NE(bgr(none, v_red), bgr(red, v_red));
  const int above = row(4.7 + 1.45 / 2) - 3;
  EXPECT_EQ(bgr(none, above), bgr(red, above));
}

}  // namespace
}  // namespace dgkit::synth
