// The front camera: Embree ray casting of the world in tiles of 8-ray packets, in parallel
// (TBB). Pixels are independent, so the image does not depend on the thread count; the seed
// drives the only randomness (rain streaks, sensor noise: render_post.cpp). Shading:
// render_shade.cpp.
#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>

#include "dgkit/core/error.hpp"
#include "dgkit/rasterize/scene.hpp"
#include "render_shade.hpp"

namespace dgkit::synth {

namespace {

constexpr int kTile = 16;                  // tile edge (px): one TBB task
constexpr int kPacketW = 4, kPacketH = 2;  // one packet of 8 rays covers 4 x 2 pixels

}  // namespace

cv::Mat render(const World& world, const CameraPose& pose, const CameraModel& camera, const Style& style,
               std::uint64_t seed, RenderStats* stats) {
  return render(world, pose, camera, style, seed, RenderOptions{}, stats);
}

cv::Mat render(const World& world, const CameraPose& pose, const CameraModel& camera, const Style& style,
               std::uint64_t seed, const RenderOptions& opts, RenderStats* stats) {
  return render(world, pose, camera, style, seed, {}, opts, stats);
}

cv::Mat render(const World& world, const CameraPose& pose, const CameraModel& camera, const Style& style,
               std::uint64_t seed, const std::vector<Part>& parts, const RenderOptions& opts, RenderStats* stats) {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0))
    throw UsageError("camera model: width, height, fx and fy must be positive (got " + std::to_string(camera.width) +
                     "x" + std::to_string(camera.height) + ", fx " + std::to_string(camera.fx) + ", fy " +
                     std::to_string(camera.fy) + ")");
  const auto* impl = dynamic_cast<const detail::WorldImpl*>(&world);
  if (impl == nullptr) throw std::logic_error("render: the world was not made by World::from_*");
  const auto start = std::chrono::steady_clock::now();
  const detail::PartScene part_scene(impl->device(), parts);
  const detail::Shader shader(*impl, style, pose, &part_scene);
  const Eigen::Matrix3f R = pose.R_world_camera.cast<float>();
  const Eigen::Vector3f origin = pose.position.cast<float>();

  cv::Mat3f radiance(camera.height, camera.width);
  tbb::combinable<std::uint64_t> rays([] { return std::uint64_t{0}; });
  const int tiles_y = (camera.height + kTile - 1) / kTile;
  const int tiles_x = (camera.width + kTile - 1) / kTile;
  tbb::parallel_for(tbb::blocked_range2d<int>(0, tiles_y, 0, tiles_x), [&](const auto& r) {
    rasterize::set_denormal_flags_for_this_thread();
    std::uint64_t local = 0;
    detail::Packet p;
    for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
      for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx) {
        const int y0 = ty * kTile, x0 = tx * kTile;
        const int y1 = std::min(y0 + kTile, camera.height);
        const int x1 = std::min(x0 + kTile, camera.width);
        for (int py = y0; py < y1; py += kPacketH)
          for (int px = x0; px < x1; px += kPacketW) {
            for (int i = 0; i < 8; ++i) {
              const int u = px + i % kPacketW, v = py + i / kPacketW;
              p.valid[i] = (u < x1 && v < y1) ? -1 : 0;
              p.u[i] = u;
              p.v[i] = v;
              // OpenCV pinhole: pixel centres at integer coordinates.
              const Eigen::Vector3f dc(static_cast<float>((u - camera.cx) / camera.fx),
                                       static_cast<float>((v - camera.cy) / camera.fy), 1.0f);
              p.org[i] = origin;
              p.dir[i] = (R * dc).normalized();
            }
            local += opts.trace == TraceMode::kPacket8 ? shader.trace(p) : shader.trace_single(p);
            for (int i = 0; i < 8; ++i)
              if (p.valid[i]) radiance(p.v[i], p.u[i]) = {p.color[i].x(), p.color[i].y(), p.color[i].z()};
          }
      }
    rays.local() += local;
  });

  detail::add_rain(radiance, style, seed);
  cv::Mat out = detail::develop(radiance, style, seed);
  if (stats) {
    stats->rays = rays.combine(std::plus<>());
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace dgkit::synth
