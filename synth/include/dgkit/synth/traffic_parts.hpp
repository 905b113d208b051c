#pragma once
// What the camera sees of the traffic (traffic.hpp) at one recorded step: the render's moving
// parts (render.hpp) of every light (pole, mast arm, lamp head with the phase's lamp lit, stop
// line) and every vehicle on the road (body, cabin, tyres, brake lights lit when it brakes or
// stands).
#include <cstddef>
#include <vector>

#include "dgkit/synth/render.hpp"
#include "dgkit/synth/traffic.hpp"

namespace dgkit::synth {

// Parts at recorded step `record` (Actor::states index) and drive time t (s): the lights' phase.
std::vector<Part> traffic_parts(const Traffic& traffic, std::size_t record, double t);

// Whether a vehicle in this state shows its brake lights (braking harder than 0.4 m/s², or
// standing).
bool brake_lights_on(const ActorState& s);

}  // namespace dgkit::synth
