// The traffic's ground truth beside the raw log (docs/dgsynth.md): scene.csv, what the ego
// faces at each camera frame with a tag for scoring per scenario (dgeval --tags), and
// traffic.csv, every light's phase and every other vehicle's pose at each camera frame.
#include <string>

#include "dgkit/synth/traffic_parts.hpp"
#include "writers_common.hpp"

namespace dgkit::synth::detail {

namespace {

constexpr double kHorizonS = 3.0;  // the futures scored: a light or lead within reach of them matters
constexpr double kReachM = 15.0;

}  // namespace

std::string scene_tag(const SceneState& sc, double speed) {
  const double reach = speed * kHorizonS + kReachM;
  const bool light = sc.light >= 0 && sc.light_distance_m <= reach, lead = sc.lead >= 0 && sc.lead_gap_m <= reach;
  if (light && lead) return sc.lead_gap_m < sc.light_distance_m ? "lead" : "light";  // the nearer one
  return light ? "light" : lead ? "lead" : "free";
}

std::string scene_csv(const Drive& d, const RawLog& log, const std::string& sequence) {
  std::string out =
      "sequence,index,t_ns,tag,light_id,light_distance_m,light_phase,lead_id,lead_gap_m,lead_speed,speed\n";
  for (std::size_t i = 0; i < log.images.size(); ++i) {
    const std::size_t k = log.images[i].state;
    const SceneState& sc = d.scene.at(k / d.traffic.every);
    const double v = d.states[k].speed;
    const bool light = sc.light >= 0, lead = sc.lead >= 0;
    out += sequence + "," + std::to_string(i) + "," + std::to_string(log.images[i].t_ns) + "," + scene_tag(sc, v) +
           "," + (light ? std::to_string(d.traffic.lights[static_cast<std::size_t>(sc.light)].id) : "") + "," +
           (light ? g(sc.light_distance_m) : "") + "," +
           (light ? std::string(kLightPhaseNames.name(sc.light_phase)) : "") + "," +
           (lead ? std::to_string(d.traffic.vehicles[static_cast<std::size_t>(sc.lead)].id) : "") + "," +
           (lead ? g(sc.lead_gap_m) : "") + "," + (lead ? g(sc.lead_speed) : "") + "," + g(v) + "\n";
  }
  return out;
}

std::string traffic_csv(const Drive& d, const RawLog& log) {
  std::string out = "index,t_ns,kind,id,x,y,yaw,speed,accel,phase,brake_lights\n";
  for (std::size_t i = 0; i < log.images.size(); ++i) {
    const std::size_t k = log.images[i].state, r = k / d.traffic.every;
    const std::string head = std::to_string(i) + "," + std::to_string(log.images[i].t_ns) + ",";
    const double t = d.states[k].t;
    for (const TrafficLight& L : d.traffic.lights)
      if (L.drawn)
        out += head + "light," + std::to_string(L.id) + "," + g(L.stop.x) + "," + g(L.stop.y) + "," + g(L.heading) +
               ",0,0," + std::string(kLightPhaseNames.name(L.phase_at(t))) + ",\n";
    for (const Actor& a : d.traffic.vehicles) {
      const ActorState& st = a.states.at(r);
      if (!st.present) continue;
      out += head + std::string(kActorKindNames.name(a.kind)) + "," + std::to_string(a.id) + "," + g(st.x) + "," +
             g(st.y) + "," + g(st.yaw) + "," + g(st.speed) + "," + g(st.accel) + ",," +
             (brake_lights_on(st) ? "1" : "0") + "\n";
    }
  }
  return out;
}

}  // namespace dgkit::synth::detail
