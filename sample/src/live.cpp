#include "dgkit/sample/live.hpp"

#include <cmath>
#include <numbers>
#include <random>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/rasterize/frames.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/map/load.hpp"
#include "dgkit/rasterize/scene.hpp"
#include "dgkit/rasterize/surface.hpp"

namespace dgkit::sample {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::string LiveOptions::check() const {
  if (map.empty()) return "map = '': live route maps need a map file";
  if (!(jitter_heading_rad >= 0 && jitter_heading_rad <= 3.15))
    return "jitter_heading_rad = " + text::format_double(jitter_heading_rad) + ": must be in [0, pi]";
  if (!(jitter_offset_m >= 0 && jitter_offset_m <= 100))
    return "jitter_offset_m = " + text::format_double(jitter_offset_m) + ": must be in [0, 100] m";
  if (std::string e = crop.check(); !e.empty()) return "crop." + e;
  if (std::string e = route.check(); !e.empty()) return "route." + e;
  return {};
}

LiveOptions live_options(const std::string& map, map::RouteSource route, int crop_width, int crop_height,
                         double resolution, double jitter_heading_deg, double jitter_offset_m, std::uint64_t seed) {
  LiveOptions o;
  o.map = map;
  o.crop.width = crop_width;
  o.crop.height = crop_height;
  o.crop.resolution = resolution;
  o.route.source = route;
  o.jitter_heading_rad = jitter_heading_deg * std::numbers::pi / 180.0;
  o.jitter_offset_m = jitter_offset_m;
  o.seed = seed;
  return o;
}

LiveRoutemaps::LiveRoutemaps(const Dataset& ds, LiveOptions opts) : opts_(std::move(opts)) {
  throw_if_invalid(opts_.check());
  map::MapOptions mo;
  mo.strict = opts_.strict;
  const LocalFrame frame(ds.manifest.frame, ds.manifest.origin);
  // Only what the crops reach, jittered poses included (dgraster batch reads the same).
  mo.region = rasterize::map_region(ds.sequences, opts_.crop, opts_.route, std::sqrt(2.0) * opts_.jitter_offset_m);
  map::LoadedMap loaded = map::load_map({opts_.map, mo, opts_.cache}, frame);
  graph_ = std::make_unique<map::RoadGraph>(std::move(loaded.graph));
  warnings_ = std::move(loaded.warnings);
  if (!loaded.cache_note.empty()) warnings_.push_back("map_cache: " + loaded.cache_note);
  scene_ = std::make_unique<rasterize::Scene>(*graph_);
  router_ = std::make_unique<rasterize::FrameRouter>(ds, *graph_, opts_.route, opts_.crop);
}

LiveRoutemaps::~LiveRoutemaps() = default;

const map::MapStats& LiveRoutemaps::map_stats() const { return graph_->stats; }

void LiveRoutemaps::render(std::size_t seq, std::size_t frame, std::uint64_t draw, rasterize::CropImage& out) const {
  const map::Pose2 truth = router_->pose(seq, frame);
  const std::vector<map::Vec2> route = router_->route(seq, frame, truth);
  map::Pose2 pose = truth;
  if (opts_.jitter()) {
    std::mt19937_64 rng(mix64(mix64(opts_.seed ^ 0x6a6974746572ULL) ^ mix64(draw)));
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double along = u(rng) * opts_.jitter_offset_m, across = u(rng) * opts_.jitter_offset_m;
    const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
    pose.x += c * along - s * across;
    pose.y += s * along + c * across;
    pose.yaw += u(rng) * opts_.jitter_heading_rad;
  }
  std::unique_ptr<rasterize::Rasterizer> r;
  {
    std::lock_guard lock(pool_mutex_);
    if (!pool_.empty()) {
      r = std::move(pool_.back());
      pool_.pop_back();
    }
  }
  if (!r) r = std::make_unique<rasterize::Rasterizer>(*scene_, opts_.crop);
#if defined(__SSE__)
  const unsigned int csr = _mm_getcsr();  // the caller's floating-point mode (Python's, say)
#endif
  rasterize::set_denormal_flags_for_this_thread();
  r->render(pose, route, out);
#if defined(__SSE__)
  _mm_setcsr(csr);
#endif
  std::lock_guard lock(pool_mutex_);
  pool_.push_back(std::move(r));
}

}  // namespace dgkit::sample
