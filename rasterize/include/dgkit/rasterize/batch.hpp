#pragma once
// Crops for every frame of a dataset, stored beside it (docs/dgraster.md#layout):
//   DATASET/routemaps/<name>/<sequence>/<index:06d>.png   one crop per frame (store png), or
//   DATASET/routemaps/<name>/<sequence>/<first:06d>.dgcrops  packs of up to 256 crops (store
//                                                            packed, crop_pack.hpp)
//   DATASET/routemaps/<name>/options.json                 effective options, written first
//   DATASET/routemaps/<name>/index.csv                    sequence,index,image (complete runs)
//   DATASET/routemaps/<name>/routemaps.json               options + counts, written last
//   DATASET/routemaps/<name>/index.shard-K-of-N.csv       what shard K wrote (--shard K/N)
//   DATASET/routemaps/<name>/routemaps.shard-K-of-N.json  its counts
// Every file is written atomically. A crop that exists is complete and is kept on a re-run
// (resume after a kill); options.json makes sure it was made with the same options.
// Shard K of N (0 <= K < N) takes the frames whose position in the dataset (sequence order,
// then index) is K modulo N: disjoint and complete. merge_shards (or a run without --shard)
// writes index.csv once every frame has its crop.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "dgkit/core/dataset.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/map/route.hpp"

namespace dgkit::rasterize {

// The road map's types, as the drawing uses them (dgkit/map).
using map::RoadGraph;
using map::RouteOptions;
using map::RouteSource;

inline constexpr const char* kRoutemapsDir = "routemaps";

enum class CropStore { kPng, kPacked };
inline constexpr auto kCropStoreNames =
    make_enum_table<CropStore>({{CropStore::kPng, "png"}, {CropStore::kPacked, "packed"}});

struct BatchOptions {
  std::string name = "default";       // the set: DATASET/routemaps/<name>/
  CropStore store = CropStore::kPng;  // one PNG file per crop, or packs (docs/format.md)
  CropOptions crop;
  RouteOptions route;
  int shard_index = 0;  // K
  int shard_count = 1;  // N
  bool progress = false;
  std::string check() const;
};

struct BatchReport {
  std::int64_t frames = 0;      // in the dataset
  std::int64_t selected = 0;    // in this shard
  std::int64_t written = 0;     // crops rendered now
  std::int64_t kept = 0;        // crops already there (resumed)
  std::int64_t no_route = 0;    // rendered crops whose route source gave no route
  std::filesystem::path index;  // the index file written
};

// Relative path of a frame's crop inside the dataset.
std::string crop_path(const std::string& name, const std::string& sequence, std::int64_t index);

// record: the effective options to store (map file and digest, crop and route options, dgkit
// version; "store": "packed" is added for packed sets); compared with options.json of an
// existing set (UsageError when different).
BatchReport run_batch(const Dataset& ds, const RoadGraph& g, const Scene& scene, const BatchOptions& opts,
                      const nlohmann::json& record);

// Assembles index.csv and routemaps.json from the shard files of a set; DataError naming what
// is missing (a shard, a frame's crop, a frame in its pack) or overlapping.
BatchReport merge_shards(const Dataset& ds, const std::string& name);

}  // namespace dgkit::rasterize
