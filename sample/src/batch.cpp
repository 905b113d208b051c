// make_batch and mirror_sample (source.hpp): batches of a DataSource's samples, on its public
// interface only.
#include <algorithm>

#include "dgkit/sample/source.hpp"

namespace dgkit::sample {

Batch make_batch(const DataSource& src, const std::vector<std::size_t>& samples, bool images, std::uint64_t draw) {
  Batch b;
  b.n = int(samples.size());
  b.k = int(src.times().size());
  b.channels = src.channels();
  b.height = src.options().height;
  b.width = src.options().width;
  const std::size_t img = src.image_floats();
  images = images && img > 0;
  if (images) b.images.resize(img * b.n);
  b.speed.resize(b.n);
  b.accel.resize(b.n);
  b.history_points = std::max(src.options().history_points, 0);
  const std::size_t hrow = 2 * std::size_t(b.history_points);
  b.history.resize(hrow * b.n);
  b.future.resize(std::size_t(b.n) * b.k * 2);
  b.heading.resize(std::size_t(b.n) * b.k);
  b.mask.resize(std::size_t(b.n) * b.k);
  b.env.resize(b.n);
  b.sample.resize(b.n);
  for (int j = 0; j < b.n; ++j) {
    const std::size_t s = samples[j];
    if (images) src.load_image(s, b.images.data() + img * j, mix64(draw ^ mix64(std::uint64_t(j))));
    src.load_future(s, b.future.data() + std::size_t(j) * b.k * 2, b.heading.data() + std::size_t(j) * b.k,
                    b.mask.data() + std::size_t(j) * b.k);
    b.speed[j] = src.speed(s);
    b.accel[j] = src.accel(s);
    if (hrow > 0) std::copy_n(src.history(s), hrow, b.history.data() + hrow * j);
    b.env[j] = src.samples()[s].env;
    b.sample[j] = std::int64_t(s);
  }
  return b;
}

void mirror_sample(Batch& b, int j) {
  const std::size_t k = std::size_t(b.k);
  for (std::size_t i = 0; i < k; ++i) {
    b.future[(std::size_t(j) * k + i) * 2 + 1] *= -1.0f;
    b.heading[std::size_t(j) * k + i] *= -1.0f;
  }
  const std::size_t hp = std::size_t(b.history_points);
  for (std::size_t i = 0; i < hp; ++i) b.history[(std::size_t(j) * 2 + 1) * hp + i] *= -1.0f;  // heading changes
  if (b.images.empty()) return;
  const std::size_t w = std::size_t(b.width), h = std::size_t(b.height), plane = w * h;
  float* img = b.images.data() + std::size_t(j) * std::size_t(b.channels) * plane;
  for (int c = 0; c < b.channels; ++c) {
    float* p = img + std::size_t(c) * plane;
    if (c < 3) {  // camera: columns reversed
      for (std::size_t y = 0; y < h; ++y) std::reverse(p + y * w, p + (y + 1) * w);
    } else {  // route map: rows reversed
      for (std::size_t y = 0; y < h / 2; ++y) std::swap_ranges(p + y * w, p + (y + 1) * w, p + (h - 1 - y) * w);
    }
  }
}

}  // namespace dgkit::sample
