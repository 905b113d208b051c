#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/text.hpp"
#include "batch_internal.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/crop_set.hpp"
#include "dgkit/rasterize/crop_pack.hpp"
#include "dgkit/rasterize/frames.hpp"

namespace dgkit::rasterize {

namespace fs = std::filesystem;

namespace {

using detail::Item;

std::string shard_suffix(int k, int n) { return "shard-" + std::to_string(k) + "-of-" + std::to_string(n); }

std::string index_csv(const Dataset& ds, const std::vector<Item>& items, const std::vector<std::string>& images) {
  std::string out = "sequence,index,image\n";
  for (std::size_t k = 0; k < items.size(); ++k) {
    const Sequence& s = ds.sequences[items[k].seq];
    out += s.info.name + "," + std::to_string(s.frames[items[k].frame].index) + "," + images[k] + "\n";
  }
  return out;
}

std::vector<std::string> png_paths(const Dataset& ds, const std::string& name, const std::vector<Item>& items) {
  std::vector<std::string> out;
  for (const auto& it : items)
    out.push_back(crop_path(name, ds.sequences[it.seq].info.name, ds.sequences[it.seq].frames[it.frame].index));
  return out;
}

// dgraster batch's PNG store: one file per crop; one that exists is kept.
void run_png(const Dataset& ds, const Scene& scene, const FrameRouter& router, const BatchOptions& opts,
             const std::vector<Item>& items, Progress& progress, detail::Counters& counts) {
  tbb::enumerable_thread_specific<std::unique_ptr<Rasterizer>> rasterizers;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items.size(), 4), [&](const auto& range) {
    set_denormal_flags_for_this_thread();
    auto& r = rasterizers.local();
    if (!r) r = std::make_unique<Rasterizer>(scene, opts.crop);
    CropImage img;
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const Sequence& seq = ds.sequences[items[k].seq];
      const Frame& f = seq.frames[items[k].frame];
      const fs::path out = ds.root / crop_path(opts.name, seq.info.name, f.index);
      if (fs::exists(out)) {
        ++counts.kept;
        progress.tick();
        continue;
      }
      const Pose2 pose = router.pose(items[k].seq, items[k].frame);
      const std::vector<Vec2> route = router.route(items[k].seq, items[k].frame, pose);
      if (opts.route.source != RouteSource::kNone && route.size() < 2) ++counts.no_route;
      r->render(pose, route, img);
      write_file_atomic(out, encode_png(img));
      ++counts.written;
      progress.tick();
    }
  });
}

// What the set holds, not what this run did (written/kept depend on where an earlier run was
// killed: a resumed run's summary must equal an uninterrupted one's).
nlohmann::json counts_json(const BatchReport& r) {
  return {{"frames", r.frames}, {"selected", r.selected}, {"no_route", r.no_route}};
}

}  // namespace

std::string BatchOptions::check() const {
  if (name.empty() || !is_contained_relative_path(name) || name.find('/') != std::string::npos)
    return "name = '" + name + "': must be one plain folder name";
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count)
    return "shard = " + std::to_string(shard_index) + "/" + std::to_string(shard_count) +
           ": expected K/N with 0 <= K < N";
  if (std::string e = crop.check(); !e.empty()) return "crop." + e;
  if (std::string e = route.check(); !e.empty()) return "route." + e;
  return {};
}

std::string crop_path(const std::string& name, const std::string& sequence, std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld.png", static_cast<long long>(index));
  return std::string(kRoutemapsDir) + "/" + name + "/" + sequence + "/" + buf;
}

BatchReport run_batch(const Dataset& ds, const RoadGraph& g, const Scene& scene, const BatchOptions& opts,
                      const nlohmann::json& options_record) {
  throw_if_invalid(opts.check());
  nlohmann::json record = options_record;
  if (opts.store == CropStore::kPacked) record["store"] = "packed";  // only then: PNG sets resume unchanged
  const fs::path set_dir = ds.root / kRoutemapsDir / opts.name;
  fs::create_directories(set_dir);
  const fs::path options_file = set_dir / "options.json";
  if (fs::exists(options_file)) {
    const auto old = nlohmann::json::parse(read_file(options_file), nullptr, false);
    if (old != record) {
      std::string diff;
      if (old.is_object())
        for (const auto& [k, v] : record.items())
          if (!old.contains(k) || old[k] != v) diff += (diff.empty() ? "" : ", ") + k;
      if (old.is_object())
        for (const auto& [k, v] : old.items())
          if (!record.contains(k)) diff += (diff.empty() ? "" : ", ") + k;
      throw UsageError("routemaps set '" + opts.name + "' in " + ds.root.string() +
                       " was made with different options (" + (diff.empty() ? "format" : diff) +
                       "); choose another name or remove " + set_dir.string());
    }
  } else {
    write_file_atomic(options_file, record.dump(2) + "\n");
  }

  BatchReport rep;
  std::vector<Item> items;
  std::size_t ordinal = 0;
  for (std::size_t s = 0; s < ds.sequences.size(); ++s)
    for (std::size_t f = 0; f < ds.sequences[s].frames.size(); ++f, ++ordinal)
      if (static_cast<int>(ordinal % opts.shard_count) == opts.shard_index) items.push_back({s, f});
  rep.frames = static_cast<std::int64_t>(ordinal);
  rep.selected = static_cast<std::int64_t>(items.size());
  for (const auto& s : ds.sequences) fs::create_directories(set_dir / s.info.name);

  const FrameRouter router(ds, g, opts.route, opts.crop);

  {  // temporaries of a killed run of this shard (other shards may be writing theirs)
    std::vector<fs::path> mine;
    if (opts.store == CropStore::kPng)
      for (const auto& rel : png_paths(ds, opts.name, items)) mine.push_back(ds.root / rel);
    const std::string sfx = opts.shard_count > 1 ? "." + shard_suffix(opts.shard_index, opts.shard_count) : "";
    mine.push_back(set_dir / ("index" + sfx + ".csv"));
    mine.push_back(set_dir / ("routemaps" + sfx + ".json"));
    mine.push_back(options_file);
    remove_stale_temporaries_of(mine);
  }
  Progress progress("crops", rep.selected, opts.progress);
  detail::Counters counts;
  std::vector<std::string> images;
  if (opts.store == CropStore::kPacked) {
    images = detail::run_packed(ds, scene, router, opts, items, progress, counts);
  } else {
    run_png(ds, scene, router, opts, items, progress, counts);
    images = png_paths(ds, opts.name, items);
  }
  progress.finish();
  rep.written = counts.written;
  rep.kept = counts.kept;
  rep.no_route = counts.no_route;

  nlohmann::json summary = record;
  summary["counts"] = counts_json(rep);
  if (opts.store == CropStore::kPacked) summary["files"] = detail::pack_checksums(ds, images);
  if (opts.shard_count > 1) {
    const std::string sfx = shard_suffix(opts.shard_index, opts.shard_count);
    rep.index = set_dir / ("index." + sfx + ".csv");
    write_file_atomic(rep.index, index_csv(ds, items, images));
    summary["shard"] = {{"index", opts.shard_index}, {"count", opts.shard_count}};
    write_file_atomic(set_dir / ("routemaps." + sfx + ".json"), summary.dump(2) + "\n");
  } else {
    rep.index = set_dir / "index.csv";
    write_file_atomic(rep.index, index_csv(ds, items, images));
    write_file_atomic(set_dir / "routemaps.json", summary.dump(2) + "\n");
  }
  return rep;
}

namespace {

using FrameKey = std::pair<std::string, std::int64_t>;

// The finished shards' index files, by K; all of one count N, every K < N present.
std::map<int, fs::path> finished_shards(const fs::path& set_dir, int& count) {
  const std::regex re(R"(index\.shard-([0-9]+)-of-([0-9]+)\.csv)");
  std::map<int, fs::path> shards;
  count = 0;
  for (const auto& e : fs::directory_iterator(set_dir)) {
    std::smatch m;
    const std::string fn = e.path().filename().string();
    if (!std::regex_match(fn, m, re)) continue;
    std::int64_t k64 = 0, n64 = 0;
    if (!text::parse_int64(m[1].str(), k64) || !text::parse_int64(m[2].str(), n64) || k64 > 1000000 || n64 > 1000000)
      throw DataError(e.path().string(), 0, "shard number out of range");
    const int n = static_cast<int>(n64);
    if (count != 0 && n != count)
      throw DataError(e.path().string(), 0,
                      "shard files of different counts (" + std::to_string(count) + " and " + std::to_string(n) +
                          ") in one set; remove the stale ones");
    count = n;
    shards[static_cast<int>(k64)] = e.path();
  }
  if (count == 0) throw DataError(set_dir.string(), 0, "no index.shard-K-of-N.csv files to merge");
  for (int k = 0; k < count; ++k)
    if (!shards.count(k))
      throw DataError(set_dir.string(), 0,
                      "shard " + std::to_string(k) + " of " + std::to_string(count) + " has not finished (no index." +
                          shard_suffix(k, count) + ".csv)");
  return shards;
}

// The shards' rows, frame -> crop (a frame in two shards is an error), and their no-route counts.
std::map<FrameKey, std::string> shard_rows(const std::map<int, fs::path>& shards, const fs::path& set_dir, int count,
                                           BatchReport& rep) {
  std::map<FrameKey, std::string> rows;
  for (const auto& [k, path] : shards) {
    for (auto& r : read_crop_index(path)) {
      const FrameKey key{r.sequence, r.index};
      if (!rows.emplace(key, std::move(r.image)).second)
        throw DataError(path.string(), r.line,
                        "frame " + key.first + "/" + std::to_string(key.second) + " is also in another shard");
    }
    const auto j =
        nlohmann::json::parse(read_file(set_dir / ("routemaps." + shard_suffix(k, count) + ".json")), nullptr, false);
    if (j.is_object() && j.contains("counts") && j["counts"].is_object() && j["counts"].contains("no_route") &&
        j["counts"]["no_route"].is_number_integer())
      rep.no_route += j["counts"]["no_route"].get<std::int64_t>();
  }
  return rows;
}

// Every dataset frame in dataset order with its crop, which must exist (and, packed, hold it).
void merged_items(const Dataset& ds, const std::string& name, const fs::path& set_dir,
                  std::map<FrameKey, std::string>& rows, bool packed, std::vector<Item>& items,
                  std::vector<std::string>& images) {
  std::map<FrameKey, detail::PackedFrame> in_packs;
  if (packed) in_packs = detail::packed_frames(ds, name, 0, 0);
  for (std::size_t s = 0; s < ds.sequences.size(); ++s)
    for (std::size_t f = 0; f < ds.sequences[s].frames.size(); ++f) {
      const auto& seq = ds.sequences[s];
      const FrameKey key{seq.info.name, seq.frames[f].index};
      const auto it = rows.find(key);
      if (it == rows.end())
        throw DataError(set_dir.string(), 0,
                        "frame " + key.first + "/" + std::to_string(key.second) +
                            " is in no shard index (was the dataset changed?)");
      if (!fs::exists(ds.root / it->second))
        throw DataError(set_dir.string(), 0, "crop " + it->second + " is listed but missing");
      if (packed && (!in_packs.count(key) || in_packs[key].pack != it->second))
        throw DataError(
            (ds.root / it->second).string(), 0,
            "frame " + key.first + "/" + std::to_string(key.second) + " is listed in this pack but not in it");
      items.push_back({s, f});
      images.push_back(it->second);
    }
  if (rows.size() != items.size())
    throw DataError(set_dir.string(), 0,
                    std::to_string(rows.size() - items.size()) + " shard rows name frames not in the dataset");
}

}  // namespace

BatchReport merge_shards(const Dataset& ds, const std::string& name) {
  const fs::path set_dir = ds.root / kRoutemapsDir / name;
  if (!fs::is_directory(set_dir))
    throw DataError(set_dir.string(), 0, "no routemaps set '" + name + "' in this dataset");
  int count = 0;
  const auto shards = finished_shards(set_dir, count);
  BatchReport rep;
  auto rows = shard_rows(shards, set_dir, count, rep);
  auto summary = nlohmann::json::parse(read_file(set_dir / "options.json"));
  const bool packed = summary.value("store", std::string("png")) == "packed";
  std::vector<Item> items;
  std::vector<std::string> images;
  merged_items(ds, name, set_dir, rows, packed, items, images);
  rep.frames = rep.selected = static_cast<std::int64_t>(items.size());
  summary["counts"] = counts_json(rep);
  if (packed) summary["files"] = detail::pack_checksums(ds, images);
  summary["merged_shards"] = count;
  rep.index = set_dir / "index.csv";
  write_file_atomic(rep.index, index_csv(ds, items, images));
  write_file_atomic(set_dir / "routemaps.json", summary.dump(2) + "\n");
  return rep;
}

}  // namespace dgkit::rasterize
