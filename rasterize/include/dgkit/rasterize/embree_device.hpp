#pragma once
// The one way dgkit opens and checks an Embree device (the road surface's point queries here,
// dgsynth's world in synth/). Only .cpp files include this header: Embree stays out of every
// other public header.
#include <embree3/rtcore.h>

namespace dgkit::rasterize {

// A new Embree device (default configuration); std::runtime_error when Embree cannot make one.
RTCDevice new_embree_device();

// std::runtime_error "embree: WHAT failed (error N)" when dev holds an error; clears it.
void check_embree(RTCDevice dev, const char* what);

}  // namespace dgkit::rasterize
