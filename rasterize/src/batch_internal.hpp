#pragma once
// Shared by batch.cpp (PNG files, shards, merge) and batch_packed.cpp (packs).
#include <atomic>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dgkit/core/progress.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/frames.hpp"

namespace dgkit::rasterize::detail {

struct Item {
  std::size_t seq = 0, frame = 0;
};

struct Counters {
  std::atomic<std::int64_t> written{0}, kept{0}, no_route{0};
};

// Renders the items missing from the set's packs into new packs (up to kPackFrames each,
// atomically); returns each item's image path (the pack holding it), relative to the dataset.
std::vector<std::string> run_packed(const Dataset& ds, const Scene& scene, const FrameRouter& router,
                                    const BatchOptions& opts, const std::vector<Item>& items, Progress& progress,
                                    Counters& counts);

// Frames found in the set's packs: (sequence, index) -> pack path relative to the dataset, and
// the record number in it. DataError for a pack that does not read, holds a frame another pack
// holds too, or (width > 0) has another crop size.
struct PackedFrame {
  std::string pack;
  std::size_t record = 0;
};
std::map<std::pair<std::string, std::int64_t>, PackedFrame> packed_frames(const Dataset& ds, const std::string& name,
                                                                          int width, int height);

// {"relative/path": {"bytes": N, "sha256": "…"}} of the distinct packs among paths.
nlohmann::json pack_checksums(const Dataset& ds, const std::vector<std::string>& paths);

}  // namespace dgkit::rasterize::detail
