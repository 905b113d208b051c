#pragma once
// Private to the drive and the writers: seeded random numbers that are the same on every
// platform (std::normal_distribution is implementation-defined, so normals are Box-Muller).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace dgkit::synth::detail {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  // An independent stream per (seed, stream id).
  Rng(std::uint64_t seed, std::uint64_t stream) : g_(mix(seed ^ mix(stream + 0x51ED27u))) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double normal() {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  std::uint64_t below(std::uint64_t n) { return g_() % n; }

  static std::uint64_t mix(std::uint64_t x) {  // splitmix64
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  }

 private:
  std::mt19937_64 g_;
};

}  // namespace dgkit::synth::detail
