// Speed of dgsynth's renderer (docs/dgsynth-render.md#speed) on samples/osm/oxford.osm.bz2:
// rays per second for every built-in style at 320x240 (the demo's preview size: the style's
// horizontal field of view, square pixels) and at the style's native size, with the renderer's
// 8-ray packets (rtcIntersect8 / rtcOccluded8) and, as the baseline measured in the same run,
// the same shading with one ray at a time (rtcIntersect1 / rtcOccluded1); the ratio is
// packets / single. All cores (TBB), best of R runs over the same N camera poses.
//
//   bench_synth [--frames N] [--repeat R] [--threads T]
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dgkit/synth/render.hpp"

using namespace dgkit;
using namespace dgkit::synth;

namespace {

using Clock = std::chrono::steady_clock;

// The preview camera: w x h with the style's horizontal field of view and square pixels.
CameraModel preview(const CameraModel& c, int w, int h) {
  CameraModel p;
  p.width = w;
  p.height = h;
  p.fx = p.fy = c.fx * w / c.width;
  p.cx = (c.cx + 0.5) * w / c.width - 0.5;
  p.cy = 0.5 * h - 0.5 + ((c.cy + 0.5) / c.height - 0.5) * h;
  return p;
}

struct Result {
  double rays_per_s = 0, ms_per_frame = 0;
  std::uint64_t rays = 0;
};

Result measure(const World& world, const std::vector<CameraPose>& poses, const CameraModel& cam, const Style& st,
               TraceMode mode, int repeat) {
  Result best;
  RenderOptions opts;
  opts.trace = mode;
  for (int r = 0; r < repeat; ++r) {
    std::uint64_t rays = 0;
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < poses.size(); ++i) {
      RenderStats s;
      (void)render(world, poses[i], cam, st, 1000 + i, opts, &s);
      rays += s.rays;
    }
    const double sec = std::chrono::duration<double>(Clock::now() - t0).count();
    const double rps = static_cast<double>(rays) / sec;
    const auto n = static_cast<double>(poses.size());
    if (rps > best.rays_per_s) best = {rps, 1e3 * sec / n, rays / poses.size()};
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 4, repeat = 2, threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames")) frames = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--threads")) threads = std::max(1, std::atoi(argv[i + 1]));
  }
  const int nthreads = threads > 0 ? threads : tbb::info::default_concurrency();
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(nthreads));

  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0});
  auto t0 = Clock::now();
  const auto world = World::from_osm(std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2", frame);
  const double t_world = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto& g = world->graph();
  const WorldStats& ws = world->stats();

  // Vehicle poses on the middle of evenly spaced edges, heading along them.
  std::vector<std::pair<Eigen::Vector3d, double>> vehicles;
  for (int i = 0; i < frames; ++i) {
    const auto& e = g.edges[(g.edges.size() * (2 * i + 1)) / (2 * frames)];
    const auto a = g.nodes[e.from], b = g.nodes[e.to];
    vehicles.push_back({Eigen::Vector3d(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.0), std::atan2(b.y - a.y, b.x - a.x)});
  }

  std::printf(
      "dgsynth render bench: samples/osm/oxford.osm.bz2 (%zu road triangles, %zu buildings, "
      "%zu building triangles, %zu marking quads; world built in %.2f s)\n",
      ws.road_triangles, ws.buildings, ws.building_triangles, ws.marking_quads, t_world);
  std::printf(
      "%d frames per style and size, best of %d runs, %d threads (TBB); rays = primary + "
      "shadow + wet-road reflection\n\n",
      frames, repeat, nthreads);
  std::printf("%-16s %-10s %12s %10s %14s %14s %8s\n", "style", "size", "rays/frame", "ms/frame", "packet rays/s",
              "single rays/s", "ratio");
  double log_ratio = 0;
  int n = 0;
  for (const auto& name : style_names()) {
    const Style& st = style(name);
    std::vector<CameraPose> poses;
    for (const auto& [p, yaw] : vehicles) poses.push_back(camera_pose(p, yaw, 0.0, 0.0, st.mount));
    for (const CameraModel& cam : {preview(st.camera, 320, 240), st.camera}) {
      const Result pk = measure(*world, poses, cam, st, TraceMode::kPacket8, repeat);
      const Result one = measure(*world, poses, cam, st, TraceMode::kSingle, repeat);
      const std::string size = std::to_string(cam.width) + "x" + std::to_string(cam.height);
      std::printf("%-16s %-10s %12llu %10.1f %13.2fM %13.2fM %7.2fx\n", name.c_str(), size.c_str(),
                  static_cast<unsigned long long>(pk.rays), pk.ms_per_frame, pk.rays_per_s / 1e6, one.rays_per_s / 1e6,
                  pk.rays_per_s / one.rays_per_s);
      log_ratio += std::log(pk.rays_per_s / one.rays_per_s);
      ++n;
    }
  }
  std::printf("\npackets / single rays, geometric mean over styles and sizes: %.2fx\n", std::exp(log_ratio / n));
  return 0;
}
