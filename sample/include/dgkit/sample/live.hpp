#pragma once
// Route-map crops rendered at load time (no crop files): the map is read once in the dataset's
// frame, and every frame's crop is drawn as dgraster batch draws it (rasterize/frames.hpp), at
// the frame's pose or, with jitter, at a pose perturbed by a seeded draw.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dgkit/core/dataset.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/map/route.hpp"

namespace dgkit::rasterize {
class FrameRouter;
class RoadGraph;
class Scene;
struct MapStats;
}  // namespace dgkit::rasterize

namespace dgkit::sample {

struct LiveOptions {
  std::filesystem::path map;    // OSM (.osm, .osm.bz2, .pbf) or OpenDRIVE (.xodr) file
  rasterize::CropOptions crop;  // dgraster's defaults: 400×200 at 0.5 m/px
  map::RouteOptions route;      // dgraster batch's default source: graph
  // Augmentation: the crop pose is moved by a uniform draw in ±jitter_offset_m along and
  // across the heading and turned by one in ±jitter_heading_rad; 0 = the frame's pose.
  double jitter_heading_rad = 0.0;
  double jitter_offset_m = 0.0;
  std::uint64_t seed = 0;
  bool strict = false;  // a way referencing a missing node is a DataError
  // The parsed-graph cache (map::MapLoad::cache): "none", "auto" (next to the map) or a file.
  std::string cache = "none";
  bool jitter() const { return jitter_heading_rad > 0 || jitter_offset_m > 0; }
  std::string check() const;  // "" when valid, else the field, value and rule
};

// Live options from the values a user gives (dgtrain's options, the Python arguments): the
// jitter in degrees and metres.
LiveOptions live_options(const std::string& map, map::RouteSource route, int crop_width, int crop_height,
                         double resolution, double jitter_heading_deg, double jitter_offset_m, std::uint64_t seed);

// Thread-safe after construction. The dataset must outlive it.
class LiveRoutemaps {
 public:
  // Reads the map (DataError naming the file) and builds the road surface and its scene.
  LiveRoutemaps(const Dataset& ds, LiveOptions opts);
  ~LiveRoutemaps();
  LiveRoutemaps(const LiveRoutemaps&) = delete;
  LiveRoutemaps& operator=(const LiveRoutemaps&) = delete;

  const LiveOptions& options() const { return opts_; }
  const map::MapStats& map_stats() const;
  // What reading the map found that a user should hear (map::load_map's warnings, then a
  // cache that could not be used as "map_cache: ..."), in that order.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // The crop of frame `frame` of sequence `seq`; draw selects the jitter (ignored without it):
  // the same (seed, draw) always gives the same pose.
  void render(std::size_t seq, std::size_t frame, std::uint64_t draw, rasterize::CropImage& out) const;

 private:
  LiveOptions opts_;
  std::unique_ptr<map::RoadGraph> graph_;
  std::unique_ptr<rasterize::Scene> scene_;
  std::unique_ptr<rasterize::FrameRouter> router_;
  mutable std::mutex pool_mutex_;
  mutable std::vector<std::unique_ptr<rasterize::Rasterizer>> pool_;  // idle rasterizers
  std::vector<std::string> warnings_;
};

// splitmix64 finaliser: the seed mixer of every seeded draw in dgkit::sample and dgtrain.
std::uint64_t mix64(std::uint64_t x);

}  // namespace dgkit::sample
