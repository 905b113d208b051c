// Materials of the renderer (render_shade.hpp): the albedo of every surface, with its procedural
// variation (per-building colours, windows, mottled ground), the light lit lamps give off and
// how much of the wet look each material takes.
#include <cmath>

#include "render_shade.hpp"

namespace dgkit::synth::detail {

namespace {

float hash01(std::uint64_t a, std::uint64_t b = 0) {
  return static_cast<float>(uniform01(splitmix64(a * 0x9E3779B97F4A7C15ull + b)));
}

// Value noise in [0, 1): bilinear interpolation of hashed values at integer lattice points,
// smoothstep-faded.
float value_noise(float x, float y, std::uint64_t octave) {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const auto h = [&](std::int64_t a, std::int64_t b) {
    return hash01(static_cast<std::uint64_t>(a) * 0x100000001B3ull + octave, static_cast<std::uint64_t>(b));
  };
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = h(ix, iy) + (h(ix + 1, iy) - h(ix, iy)) * tx;
  const float b = h(ix, iy + 1) + (h(ix + 1, iy + 1) - h(ix, iy + 1)) * tx;
  return a + (b - a) * ty;
}

}  // namespace

// Albedo (linear RGB) of a surface point, with procedural variation: per-building colours,
// windows on walls (one row per storey), and a faint 0.5 m mottling of the ground layers.
Eigen::Vector3f albedo(const Surface& s, float& window) {
  window = 0.0f;
  // Smooth value noise (bilinear between hashed lattice values, cells of 0.7 m and 3.1 m):
  // the stains and patches of real asphalt and grass, without a visible grid.
  const auto mottle = [&](float amount) {
    const float n = 0.6f * value_noise(s.pos.x() / 0.7f, s.pos.y() / 0.7f, 1) +
                    0.4f * value_noise(s.pos.x() / 3.1f, s.pos.y() / 3.1f, 2);
    return 1.0f + amount * (2.0f * n - 1.0f);
  };
  switch (s.material) {
    case Material::kRoad: return Eigen::Vector3f(0.11f, 0.11f, 0.115f) * mottle(0.12f);
    case Material::kMarking: return {0.75f, 0.75f, 0.72f};
    case Material::kKerb: return Eigen::Vector3f(0.36f, 0.35f, 0.33f) * mottle(0.05f);
    case Material::kWall: {
      static const Eigen::Vector3f palette[] = {{0.36f, 0.19f, 0.12f}, {0.46f, 0.40f, 0.30f}, {0.56f, 0.53f, 0.47f},
                                                {0.30f, 0.28f, 0.26f}, {0.50f, 0.34f, 0.22f}, {0.62f, 0.60f, 0.55f}};
      const Eigen::Vector3f base = palette[s.object % 6];
      // Windows: a storey every 3 m, a bay every 2.6 m along the wall.
      const float along = std::abs(s.n.y()) > std::abs(s.n.x()) ? s.pos.x() : s.pos.y();
      const float fz = s.pos.z() / 3.0f - std::floor(s.pos.z() / 3.0f);
      const float fs = along / 2.6f - std::floor(along / 2.6f);
      if (s.pos.z() > 0.8f && fz > 0.3f && fz < 0.75f && fs > 0.25f && fs < 0.75f) {
        window = 1.0f;
        return {0.05f, 0.06f, 0.07f};
      }
      return base;
    }
    case Material::kRoof: {
      static const Eigen::Vector3f palette[] = {{0.20f, 0.10f, 0.08f}, {0.12f, 0.13f, 0.15f}, {0.25f, 0.24f, 0.22f}};
      return palette[s.object % 3];
    }
    case Material::kGrass: return Eigen::Vector3f(0.09f, 0.20f, 0.05f) * mottle(0.15f);
    case Material::kForest: return Eigen::Vector3f(0.04f, 0.11f, 0.03f) * mottle(0.2f);
    case Material::kPaved: return Eigen::Vector3f(0.22f, 0.21f, 0.20f) * mottle(0.06f);
    case Material::kWater: return {0.03f, 0.05f, 0.07f};
    case Material::kGround: return Eigen::Vector3f(0.17f, 0.18f, 0.15f) * mottle(0.06f);
    case Material::kPaint: {
      static const Eigen::Vector3f palette[] = {{0.70f, 0.70f, 0.68f}, {0.03f, 0.03f, 0.035f}, {0.40f, 0.41f, 0.43f},
                                                {0.45f, 0.04f, 0.03f}, {0.05f, 0.12f, 0.40f},  {0.15f, 0.15f, 0.16f},
                                                {0.08f, 0.25f, 0.10f}, {0.60f, 0.50f, 0.12f}};
      return palette[s.object % 8];
    }
    case Material::kGlass: return {0.03f, 0.035f, 0.045f};
    case Material::kMetal: return {0.22f, 0.23f, 0.22f};
    case Material::kTyre: return {0.02f, 0.02f, 0.02f};
    case Material::kLampOff: return {0.04f, 0.04f, 0.035f};
    case Material::kLampRed:
    case Material::kLampAmber:
    case Material::kLampGreen:
    case Material::kBrakeLight: return {0.05f, 0.05f, 0.05f};
    case Material::kPartMarking: return {0.75f, 0.75f, 0.72f};
    case Material::kSky: break;
  }
  return {0.5f, 0.5f, 0.5f};
}

// Light a surface gives off by itself (lit lamps), linear RGB.
Eigen::Vector3f emission(Material m) {
  switch (m) {
    case Material::kLampRed: return {3.0f, 0.12f, 0.05f};
    case Material::kLampAmber: return {2.8f, 1.3f, 0.05f};
    case Material::kLampGreen: return {0.1f, 2.6f, 1.0f};
    case Material::kBrakeLight: return {2.2f, 0.05f, 0.03f};
    default: return Eigen::Vector3f::Zero();
  }
}

// How much of the wet look a material takes (horizontal, hard surfaces most).
float wet_response(Material m) {
  switch (m) {
    case Material::kRoad: return 1.0f;
    case Material::kMarking: return 0.6f;
    case Material::kKerb: return 0.6f;
    case Material::kPaved: return 0.8f;
    case Material::kGround: return 0.5f;
    case Material::kWater: return 1.0f;
    case Material::kRoof: return 0.3f;
    case Material::kPartMarking: return 0.6f;
    default: return 0.0f;
  }
}

}  // namespace dgkit::synth::detail
