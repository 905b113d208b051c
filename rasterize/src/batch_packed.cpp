// dgraster batch --store packed: crops in packs of up to kPackFrames per file (crop_pack.hpp),
// resumable pack by pack, shard-aware (a pack holds frames of one shard and one sequence).
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <set>

#include "batch_internal.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/rasterize/crop_pack.hpp"

namespace dgkit::rasterize::detail {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kPackFrames = 256;  // crops per pack: ~2 MB, the work lost to a kill

std::string pack_path(const std::string& name, const std::string& sequence, std::int64_t first) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(first));
  return std::string(kRoutemapsDir) + "/" + name + "/" + sequence + "/" + buf + kPackExtension;
}

// Consecutive missing items of one sequence, at most kPackFrames: one pack each.
std::vector<std::vector<std::size_t>> blocks_of(const std::vector<Item>& items, const std::vector<bool>& missing) {
  std::vector<std::vector<std::size_t>> blocks;
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (!missing[k]) continue;
    if (blocks.empty() || blocks.back().size() >= kPackFrames || items[blocks.back().front()].seq != items[k].seq)
      blocks.emplace_back();
    blocks.back().push_back(k);
  }
  return blocks;
}

}  // namespace

std::map<std::pair<std::string, std::int64_t>, PackedFrame> packed_frames(const Dataset& ds, const std::string& name,
                                                                          int width, int height) {
  std::map<std::pair<std::string, std::int64_t>, PackedFrame> out;
  for (const auto& s : ds.sequences) {
    const fs::path dir = ds.root / kRoutemapsDir / name / s.info.name;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> packs;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == kPackExtension) packs.push_back(e.path());
    std::sort(packs.begin(), packs.end());
    for (const auto& file : packs) {
      const PackIndex p = read_pack_index(file);
      if (width > 0 && (p.width != width || p.height != height))
        throw DataError(file.string(), 0,
                        "crops of " + std::to_string(p.width) + "x" + std::to_string(p.height) + " px, the set's are " +
                            std::to_string(width) + "x" + std::to_string(height));
      const std::string rel = fs::relative(file, ds.root).generic_string();
      for (std::size_t i = 0; i < p.records.size(); ++i)
        if (!out.emplace(std::make_pair(s.info.name, p.records[i].frame), PackedFrame{rel, i}).second)
          throw DataError(file.string(), 0,
                          "frame " + std::to_string(p.records[i].frame) + " of sequence " + s.info.name +
                              " is also in another pack");
    }
  }
  return out;
}

std::vector<std::string> run_packed(const Dataset& ds, const Scene& scene, const FrameRouter& router,
                                    const BatchOptions& opts, const std::vector<Item>& items, Progress& progress,
                                    Counters& counts) {
  const auto have = packed_frames(ds, opts.name, opts.crop.width, opts.crop.height);
  std::vector<std::string> image(items.size());
  std::vector<bool> missing(items.size(), true);
  for (std::size_t k = 0; k < items.size(); ++k) {
    const Sequence& seq = ds.sequences[items[k].seq];
    const auto it = have.find({seq.info.name, seq.frames[items[k].frame].index});
    if (it == have.end()) continue;
    image[k] = it->second.pack;
    missing[k] = false;
    ++counts.kept;
    progress.tick();
  }
  const auto blocks = blocks_of(items, missing);
  {  // temporaries of a killed run of these packs
    std::vector<fs::path> mine;
    for (const auto& b : blocks) {
      const Sequence& seq = ds.sequences[items[b.front()].seq];
      mine.push_back(ds.root / pack_path(opts.name, seq.info.name, seq.frames[items[b.front()].frame].index));
    }
    remove_stale_temporaries_of(mine);
  }
  tbb::enumerable_thread_specific<std::unique_ptr<Rasterizer>> rasterizers;
  for (const auto& block : blocks) {
    std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> crops(block.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, block.size(), 4), [&](const auto& range) {
      set_denormal_flags_for_this_thread();
      auto& r = rasterizers.local();
      if (!r) r = std::make_unique<Rasterizer>(scene, opts.crop);
      CropImage img;
      for (std::size_t j = range.begin(); j != range.end(); ++j) {
        const Item& it = items[block[j]];
        const Pose2 pose = router.pose(it.seq, it.frame);
        const std::vector<Vec2> route = router.route(it.seq, it.frame, pose);
        if (opts.route.source != RouteSource::kNone && route.size() < 2) ++counts.no_route;
        r->render(pose, route, img);
        crops[j] = {ds.sequences[it.seq].frames[it.frame].index, compress_crop(img)};
        progress.tick();
      }
    });
    const Sequence& seq = ds.sequences[items[block.front()].seq];
    const std::string rel = pack_path(opts.name, seq.info.name, crops.front().first);
    write_pack(ds.root / rel, opts.crop.width, opts.crop.height, crops);
    for (const std::size_t k : block) image[k] = rel;
    counts.written += static_cast<std::int64_t>(block.size());
  }
  return image;
}

nlohmann::json pack_checksums(const Dataset& ds, const std::vector<std::string>& paths) {
  const std::set<std::string> packs(paths.begin(), paths.end());
  nlohmann::json out = nlohmann::json::object();
  for (const auto& p : packs) out[p] = {{"bytes", fs::file_size(ds.root / p)}, {"sha256", sha256_file(ds.root / p)}};
  return out;
}

}  // namespace dgkit::rasterize::detail
