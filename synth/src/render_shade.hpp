#pragma once
// Private to the renderer: the shading of 8-ray packets, and the image-space steps after it.
#include <limits>

#include <opencv2/core.hpp>

#include "world_impl.hpp"

namespace dgkit::synth::detail {

// What a ray hit, in world terms.
struct Surface {
  bool hit = false;
  Material material = Material::kSky;
  std::uint32_t object = 0;
  float t = std::numeric_limits<float>::infinity();
  Eigen::Vector3f pos, n;  // n faces the ray
};
struct Bounces;  // the rays of a packet after its primary ones (render_shade.cpp)
struct Rays;     // 8 rays (render_shade.cpp)
struct HitRec;   // what one ray hit (render_shade.cpp)

struct Packet {
  alignas(32) int valid[8];  // -1: a pixel of the image, 0: outside (padding)
  int u[8], v[8];
  Eigen::Vector3f org[8], dir[8];
  Eigen::Vector3f color[8];  // out: linear radiance
};

// Materials (render_material.cpp): the albedo (linear RGB) of a surface point and whether it is a
// window pane; the light a surface gives off by itself (lit lamps); its share of the wet look.
Eigen::Vector3f albedo(const Surface& s, float& window);
Eigen::Vector3f emission(Material m);
float wet_response(Material m);

class Shader {
 public:
  // parts: the frame's moving parts (nullptr or an empty scene: none).
  Shader(const WorldImpl& world, const Style& style, const CameraPose& pose, const PartScene* parts = nullptr);
  // Traces and shades one packet (primary rays, shadow rays, wet-road reflections); returns
  // the number of rays cast.
  unsigned trace(Packet& p) const;

  // Single-ray path (rtcIntersect1 / rtcOccluded1, same shading): the benchmark's baseline.
  unsigned trace_single(Packet& p) const;

  Eigen::Vector3f sky(const Eigen::Vector3f& dir) const;

 private:
  template <bool kPacket>
  unsigned trace_impl(Packet& p) const;
  // trace_impl's steps: the primary rays and the secondary rays from their hits (returns the
  // rays cast), then the colour of pixel i.
  template <bool kPacket>
  unsigned bounce(const Packet& p, Bounces& b) const;
  template <bool kPacket>
  void nearest(const Rays& r, HitRec out[8], bool coherent) const;
  template <bool kPacket>
  void blocked(const Rays& r, bool out[8]) const;
  Eigen::Vector3f shade(const Packet& p, int i, const Bounces& b) const;
  Eigen::Vector3f lambert(const Surface& s, bool lit) const;     // sky ambient and the sun
  Eigen::Vector3f fog(const Eigen::Vector3f& c, float t) const;  // c seen through t metres of fog
  const WorldImpl& w_;
  const Style& s_;
  const PartScene* parts_;
  Eigen::Vector3f sun_, sun_rgb_, ambient_rgb_, zenith_, horizon_, fog_rgb_;
  float fog_density_;
};

// Rain streaks (seeded) and the contrast loss of rain, on linear radiance.
void add_rain(cv::Mat3f& radiance, const Style& style, std::uint64_t seed);
// Exposure, tone curve, sRGB encoding and sensor noise: linear RGB float -> BGR 8-bit.
cv::Mat develop(const cv::Mat3f& radiance, const Style& style, std::uint64_t seed);

}  // namespace dgkit::synth::detail
