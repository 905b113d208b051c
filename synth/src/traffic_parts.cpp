// The traffic as boxes for the renderer (traffic_parts.hpp). Sizes are those of UK and German
// street furniture and a mid-size car, rounded; the lamp head hangs over the ego's lane from a
// mast arm, so that it is in view from the stop line back.
#include "dgkit/synth/traffic_parts.hpp"

#include <cmath>

namespace dgkit::synth {

namespace {

constexpr double kPoleHeight = 5.6, kArmZ = 5.45, kHeadZ = 4.7;  // m
constexpr double kHeadDepth = 0.35, kHeadWidth = 0.55, kHeadHeight = 1.45, kLampSize = 0.36, kLampStep = 0.45;

Part box(double x, double y, double z, double yaw, double l, double w, double h, PartMaterial m,
         std::uint32_t obj = 0) {
  Part p;
  p.centre = {x, y, z};
  p.yaw = yaw;
  p.size = {l, w, h};
  p.material = m;
  p.object = obj;
  return p;
}

PartMaterial lamp(LightPhase shown, LightPhase phase, PartMaterial lit) {
  return shown == phase ? lit : PartMaterial::kLampOff;
}

void add_light(const TrafficLight& L, double t, std::vector<Part>& out) {
  const double c = std::cos(L.heading), s = std::sin(L.heading);
  const double side = L.kerb_left ? 1.0 : -1.0;  // along the left normal (-s, c)
  const double reach = L.kerb_m + 0.6;           // lane path to the pole
  const double px = L.stop.x - s * side * reach, py = L.stop.y + c * side * reach;
  out.push_back(box(px, py, kPoleHeight / 2, L.heading, 0.2, 0.2, kPoleHeight, PartMaterial::kMetal));
  out.push_back(box(L.stop.x - s * side * reach / 2, L.stop.y + c * side * reach / 2, kArmZ, L.heading, 0.15,
                    reach + 0.1, 0.15, PartMaterial::kMetal));
  out.push_back(box(L.stop.x, L.stop.y, kHeadZ, L.heading, kHeadDepth, kHeadWidth, kHeadHeight, PartMaterial::kTyre));
  const LightPhase ph = L.phase_at(t);
  const double fx = L.stop.x - c * (kHeadDepth / 2 + 0.03), fy = L.stop.y - s * (kHeadDepth / 2 + 0.03);
  out.push_back(box(fx, fy, kHeadZ + kLampStep, L.heading, 0.06, kLampSize, kLampSize,
                    lamp(LightPhase::kRed, ph, PartMaterial::kLampRed)));
  out.push_back(box(fx, fy, kHeadZ, L.heading, 0.06, kLampSize, kLampSize,
                    lamp(LightPhase::kAmber, ph, PartMaterial::kLampAmber)));
  out.push_back(box(fx, fy, kHeadZ - kLampStep, L.heading, 0.06, kLampSize, kLampSize,
                    lamp(LightPhase::kGreen, ph, PartMaterial::kLampGreen)));
  out.push_back(box(L.stop.x, L.stop.y, 0.014, L.heading, 0.4, std::max(1.0, L.lane_width_m - 0.3), 0.006,
                    PartMaterial::kMarking));
}

void add_vehicle(const Actor& a, const ActorState& st, std::vector<Part>& out) {
  const double c = std::cos(st.yaw), s = std::sin(st.yaw), L = a.length_m, W = a.width_m;
  const auto at = [&](double fwd, double left, double z, double l, double w, double h, PartMaterial m) {
    out.push_back(box(st.x + c * fwd - s * left, st.y + s * fwd + c * left, z, st.yaw, l, w, h, m, a.colour));
  };
  at(0.0, 0.0, 0.17, 0.8 * L, 0.96 * W, 0.3, PartMaterial::kTyre);
  at(0.0, 0.0, 0.3 + 0.35, L, W, 0.7, PartMaterial::kPaint);
  const double cabin_h = std::max(0.3, a.height_m - 1.0);
  at(-0.05 * L, 0.0, 1.0 + cabin_h / 2, 0.55 * L, 0.9 * W, cabin_h, PartMaterial::kGlass);
  const PartMaterial brake = brake_lights_on(st) ? PartMaterial::kBrakeLight : PartMaterial::kLampOff;
  for (double side : {-1.0, 1.0}) at(-L / 2 - 0.02, side * (W / 2 - 0.25), 0.85, 0.05, 0.3, 0.15, brake);
}

}  // namespace

bool brake_lights_on(const ActorState& s) { return s.accel < -0.4 || s.speed < 0.3; }

std::vector<Part> traffic_parts(const Traffic& traffic, std::size_t record, double t) {
  std::vector<Part> out;
  for (const TrafficLight& L : traffic.lights)
    if (L.drawn) add_light(L, t, out);
  for (const Actor& a : traffic.vehicles)
    if (record < a.states.size() && a.states[record].present) add_vehicle(a, a.states[record], out);
  return out;
}

}  // namespace dgkit::synth
