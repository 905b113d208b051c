// Image-space steps after shading: rain (streaks, blur and contrast loss), then exposure, the
// tone curve, sRGB encoding and sensor noise. Seeded, counter-based: deterministic per pixel.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "render_shade.hpp"

namespace dgkit::synth::detail {

void add_rain(cv::Mat3f& radiance, const Style& style, std::uint64_t seed) {
  const double rain = std::clamp(style.rain, 0.0, 1.0);
  if (rain <= 0) return;
  const int W = radiance.cols, H = radiance.rows;
  // Streaks: short bright slanted lines of falling drops near the lens, a count proportional
  // to the image area, lengths proportional to its height.
  cv::Mat1f streaks(H, W, 0.0f);
  const auto n = static_cast<std::int64_t>(std::llround(rain * W * H / 350.0));
  std::uint64_t state = splitmix64(seed ^ 0x5241494E00000000ull);  // "RAIN"
  const auto next = [&] {
    state = splitmix64(state);
    return uniform01(state);
  };
  const int thickness = std::max(1, static_cast<int>(std::lround(W / 800.0)));
  for (std::int64_t k = 0; k < n; ++k) {
    const double x = next() * W, y = (next() * 1.1 - 0.1) * H;
    const double len = H * (0.03 + 0.07 * next());
    const double ang = 0.15 + 0.08 * (next() - 0.5);  // from vertical
    const float value = static_cast<float>(0.04 + 0.10 * next());
    const cv::Point2d a(x, y), b(x + len * std::sin(ang), y + len * std::cos(ang));
    cv::line(streaks, cv::Point(cvRound(a.x * 16), cvRound(a.y * 16)), cv::Point(cvRound(b.x * 16), cvRound(b.y * 16)),
             cv::Scalar(value), thickness, cv::LINE_AA, 4);
  }
  // Water on the lens and in the air: a slight blur and a loss of contrast towards the fog.
  const double sigma = 0.4 + 0.8 * rain * W / 1280.0;
  cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), sigma);
  const float keep = static_cast<float>(1.0 - 0.3 * rain);
  const cv::Vec3f veil(static_cast<float>(0.3 * rain * style.fog_color.x()),
                       static_cast<float>(0.3 * rain * style.fog_color.y()),
                       static_cast<float>(0.3 * rain * style.fog_color.z()));
  for (int v = 0; v < H; ++v) {
    cv::Vec3f* row = radiance.ptr<cv::Vec3f>(v);
    const float* st = streaks.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      const float s = st[u];
      row[u] = row[u] * keep + veil + cv::Vec3f(0.85f * s, 0.88f * s, 0.92f * s);
    }
  }
}

namespace {

// Extended Reinhard with white point 2 (linear radiance * exposure -> display-linear 0..1).
float tone(float x) {
  x = std::max(0.0f, x);
  return std::min(1.0f, x * (1.0f + x / 4.0f) / (1.0f + x));
}

float srgb(float y) { return y <= 0.0031308f ? 12.92f * y : 1.055f * std::pow(y, 1.0f / 2.4f) - 0.055f; }

// Two standard normals from a counter (Box-Muller on two uniforms of one hash chain).
void gaussian2(std::uint64_t key, float& a, float& b) {
  const std::uint64_t h1 = splitmix64(key), h2 = splitmix64(h1);
  const double u1 = std::max(uniform01(h1), 1e-300), u2 = uniform01(h2);
  const double r = std::sqrt(-2.0 * std::log(u1)), t = 2.0 * M_PI * u2;
  a = static_cast<float>(r * std::cos(t));
  b = static_cast<float>(r * std::sin(t));
}

// Tone curve and sRGB encoding as a table over exposed radiance [0, kLutMax), linearly
// interpolated (within 0.01 of the 8-bit value of the exact curve); 255 above.
constexpr int kLutSize = 8192;
constexpr float kLutMax = 16.0f;
struct DisplayLut {
  float v[kLutSize + 1];
  DisplayLut() {
    for (int i = 0; i <= kLutSize; ++i) v[i] = 255.0f * srgb(tone(kLutMax * static_cast<float>(i) / kLutSize));
  }
  float operator()(float x) const {
    if (!(x > 0.0f)) return 0.0f;
    const float f = x * (kLutSize / kLutMax);
    if (f >= kLutSize) return v[kLutSize];
    const int i = static_cast<int>(f);
    return v[i] + (v[i + 1] - v[i]) * (f - static_cast<float>(i));
  }
};

}  // namespace

cv::Mat develop(const cv::Mat3f& radiance, const Style& style, std::uint64_t seed) {
  const int W = radiance.cols, H = radiance.rows;
  cv::Mat out(H, W, CV_8UC3);
  const float exposure = static_cast<float>(style.exposure);
  const float sigma = static_cast<float>(std::max(0.0, style.noise_sigma));
  const std::uint64_t key0 = splitmix64(seed ^ 0x4E4F495345000000ull);  // "NOISE"
  static const DisplayLut lut;
  tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v != r.end(); ++v) {
      const cv::Vec3f* in = radiance.ptr<cv::Vec3f>(v);
      cv::Vec3b* o = out.ptr<cv::Vec3b>(v);
      for (int u = 0; u < W; ++u) {
        const std::uint64_t px = static_cast<std::uint64_t>(v) * static_cast<std::uint64_t>(W) + u;
        float n[4] = {0, 0, 0, 0};
        if (sigma > 0) {
          gaussian2(key0 + 2 * px, n[0], n[1]);
          gaussian2(key0 + 2 * px + 1, n[2], n[3]);
        }
        for (int ch = 0; ch < 3; ++ch) {
          const float value = lut(in[u][ch] * exposure) + sigma * n[ch];
          o[u][2 - ch] = cv::saturate_cast<std::uint8_t>(value);  // RGB -> BGR, rounds
        }
      }
    }
  });
  return out;
}

}  // namespace dgkit::synth::detail
