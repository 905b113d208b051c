#pragma once
// NumPy arrays on reused buffers, for the image of each dgkit.Samples item. A DataLoader worker
// builds a batch of items, collates them into one shared-memory tensor and frees them all. From
// malloc, the next batch's images (120 KB each with float32) land on pages glibc has just
// returned to the kernel, since it trims the freed top of its heap: ~10 000 page faults more per
// epoch of the demo's 544 samples, about 14 µs each on the 2-core VM (docs/python.md#speed).
// Here a freed array's buffer goes back to a free list and the next item writes to its pages.
#include <algorithm>
#include <memory>
#include <mutex>
#include <vector>

#include "bindings.hpp"

namespace dgkit::python {

namespace pooled {

struct Buffer {
  std::size_t bytes = 0;
  std::unique_ptr<std::uint8_t[]> data;
};

// Enough for a worker's batch of items and the next; a buffer beyond it is freed.
inline constexpr std::size_t kMaxFree = 64;

struct Pool {
  std::mutex mutex;
  std::vector<Buffer> free;
};

// Never destroyed: arrays alive at interpreter exit still return their buffers to it.
inline Pool& pool() {
  static Pool* p = new Pool;
  return *p;
}

inline Buffer take(std::size_t bytes) {
  Pool& p = pool();
  {
    std::lock_guard lock(p.mutex);
    const auto it = std::find_if(p.free.begin(), p.free.end(), [&](const Buffer& b) { return b.bytes == bytes; });
    if (it != p.free.end()) {
      Buffer b = std::move(*it);
      p.free.erase(it);
      return b;
    }
  }
  return {bytes, std::make_unique_for_overwrite<std::uint8_t[]>(bytes)};
}

inline void give_back(Buffer b) {
  Pool& p = pool();
  std::lock_guard lock(p.mutex);
  if (p.free.size() < kMaxFree) p.free.push_back(std::move(b));
}

}  // namespace pooled

// A C-contiguous array of `shape`, uninitialised, whose buffer returns to the pool when NumPy
// (or a tensor sharing it, torch.from_numpy) lets go of it.
template <class T>
py::array_t<T> pooled_array(const std::vector<py::ssize_t>& shape) {
  std::size_t bytes = sizeof(T);
  for (const auto d : shape) bytes *= std::size_t(d);
  auto* owned = new pooled::Buffer(pooled::take(std::max<std::size_t>(bytes, 1)));
  const py::capsule base(owned, [](void* p) {
    auto* b = static_cast<pooled::Buffer*>(p);
    pooled::give_back(std::move(*b));
    delete b;
  });
  return py::array_t<T>(shape, reinterpret_cast<T*>(owned->data.get()), base);
}

}  // namespace dgkit::python
