// dgraster batch: a crop for every frame of a dataset (parallel, resumable, shardable);
// dgraster merge: index.csv from the shard indices.
#include <tbb/global_control.h>

#include <iostream>
#include <thread>

#include "commands.hpp"
#include "common.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/rasterize/frames.hpp"

namespace dgkit::tools::dgraster {

namespace {

struct Args {
  MapArgs map;
  CropArgs crop;
  RouteArgs route;
  std::string dataset, name = "default", shard;
  std::string poses;  // pose set to crop from (DATASET/poses/<poses>/); empty: frames.csv
  rasterize::CropStore store = rasterize::CropStore::kPng;
  int threads = 0;
  bool no_progress = false;
};

void run(const Args& a) {
  rasterize::BatchOptions bo;
  bo.name = a.name;
  bo.crop = resolve(a.crop);
  bo.route = resolve(a.route);
  if (!a.shard.empty()) {
    const auto slash = a.shard.find('/');
    try {
      if (slash == std::string::npos) throw std::invalid_argument("no slash");
      std::size_t p1 = 0, p2 = 0;
      bo.shard_index = std::stoi(a.shard.substr(0, slash), &p1);
      bo.shard_count = std::stoi(a.shard.substr(slash + 1), &p2);
      if (p1 != slash || p2 != a.shard.size() - slash - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw UsageError("--shard: expected K/N with 0 <= K < N (e.g. 0/4 as SLURM_ARRAY_TASK_ID/count), got '" +
                       a.shard + "'");
    }
  }
  bo.store = a.store;
  if (a.threads < 0) throw UsageError("--threads: must be >= 0 (0: all cores), got " + std::to_string(a.threads));
  throw_if_invalid(bo.check());
  bo.progress = !a.no_progress && Progress::stderr_is_terminal();
  Dataset ds = read_dataset_poses(a.dataset);
  if (!a.poses.empty()) ds = apply_pose_set(std::move(ds), a.poses);
  const LocalFrame frame(ds.manifest.frame, ds.manifest.origin);
  const auto g = load_map("dgraster", a.map, frame, rasterize::map_region(ds.sequences, bo.crop, bo.route));
  const auto scene = build_scene(g);
  nlohmann::json record = {
      {"dgkit_version", kVersion},
      {"map",
       {{"file", std::filesystem::path(a.map.map).filename().string()},
        {"sha256", sha256_file(a.map.map)},
        {"strict", a.map.strict}}},
      {"frame",
       {{"kind", to_string(ds.manifest.frame)},
        {"origin", {ds.manifest.origin.lat, ds.manifest.origin.lon, ds.manifest.origin.alt}}}},
      {"crop", crop_json(bo.crop)},
      {"route", route_json(bo.route)},
      {"layout",
       {{"index", "index.csv: sequence,index,image (relative to the dataset)"},
        {rasterize::kCropStoreNames.name(bo.store), "R road, G road edges, B route; 8-bit coverage"}}}};
  if (!a.poses.empty()) record["poses"] = a.poses;  // only then: older sets resume unchanged
  const int threads = a.threads > 0 ? a.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const auto rep = rasterize::run_batch(ds, g, *scene, bo, record);
  std::cout << "map: " << map::describe(g.stats) << "\n"
            << "surface: " << scene->stats().tiles_built << " of " << scene->stats().tiles << " tiles built, "
            << scene->stats().triangles << " triangles, " << scene->stats().edges << " edge segments\n"
            << "crops: " << rep.selected << " of " << rep.frames << " frames"
            << (bo.shard_count > 1 ? " (shard " + a.shard + ")" : "") << ", " << rep.written << " written, " << rep.kept
            << " kept, " << rep.no_route << " without a route -> " << rep.index.string() << "\n";
}

}  // namespace

void add_batch(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("batch", "a crop for every frame of a dataset, recorded in the dataset");
  auto a = std::make_shared<Args>();
  cmd->add_option("--dataset", a->dataset, "dgkit dataset folder")->required();
  add_map_options(cmd, a->map);
  cmd->add_option("--name", a->name, "set name: crops go to DATASET/routemaps/NAME/")->capture_default_str();
  cmd->add_option("--poses", a->poses,
                  "crop from this pose set of the dataset (e.g. icp from dgalign map) instead of frames.csv");
  cmd->add_option("--shard", a->shard, "only shard K of N (0 <= K < N): frames whose position is K mod N");
  add_enum(cmd, "--store", a->store, rasterize::kCropStoreNames,
           "png: one PNG file per crop; packed: packs of up to 256 zstd crops per sequence with an index "
           "(docs/format.md#packed-route-map-crops)");
  cmd->add_option("--threads", a->threads, "worker threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--no-progress", a->no_progress, "no progress bar even on a terminal");
  add_crop_options(cmd, a->crop);
  add_route_options(cmd, a->route, map::RouteSource::kGraph);
  cmd->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgraster
