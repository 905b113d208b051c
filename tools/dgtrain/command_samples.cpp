// dgtrain samples: the training samples a run would see, as JSON (for checks and the Python
// module's bit-identity test): the same DataSource, options and sample order as training.
#include <iostream>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/train/loader.hpp"
#include "dgkit/train/train.hpp"

namespace dgkit::tools::dgtrain {

namespace {

struct SamplesArgs {
  std::vector<std::string> datasets, maps;
  std::string output, preset = "cpu-small", config, routemaps, route, poses, inputs, map_cache;
  bool strict_map = false;
  std::vector<std::int64_t> indices;
  std::int64_t batches = 0;
  std::size_t stage = 0;
  CLI::Option *o_routemaps = nullptr, *o_map = nullptr, *o_route = nullptr, *o_map_cache = nullptr;
};

train::TrainOptions options_of(const SamplesArgs& a) {
  train::TrainOptions o = train::preset(a.preset);
  if (!a.config.empty()) train::apply_config_arg(o, a.config);
  if (a.o_routemaps->count()) o.routemaps = a.routemaps;
  if (a.o_map->count()) {
    o.map.clear();
    for (const auto& m : a.maps) o.map.push_back(std::filesystem::absolute(m).string());
  }
  if (a.o_route->count()) o.route = a.route;
  if (a.strict_map) o.strict_map = true;
  if (a.o_map_cache->count()) o.map_cache = a.map_cache;
  if (!a.poses.empty()) o.poses = a.poses;
  if (!a.inputs.empty()) o.inputs = a.inputs;
  throw_if_invalid(o.check());
  return o;
}

nlohmann::json sample_json(const sample::DataSource& src, std::size_t i) {
  const sample::Batch b = sample::make_batch(src, {i});
  const auto& ref = src.samples()[i];
  const auto& seq = src.sequence(ref);
  return {{"sample", i},
          {"dataset", ref.part},
          {"sequence", seq.info.name},
          {"index", seq.frames[ref.frame].index},
          {"env", ref.env},
          {"speed", b.speed[0]},
          {"accel", b.accel[0]},
          {"image", b.images},
          {"future", b.future},
          {"heading", b.heading},
          {"mask", b.mask}};
}

void run(const SamplesArgs& a) {
  if (a.indices.empty() && a.batches <= 0)
    throw UsageError("nothing to write: give --index I,J,... and/or --batches N");
  const train::TrainOptions o = options_of(a);
  const std::vector<std::filesystem::path> dirs(a.datasets.begin(), a.datasets.end());
  const sample::DataSource src(train::open_datasets(dirs, o.poses, o.uses_camera()), train::source_options_of(o));
  for (const auto& w : src.warnings()) std::cerr << "dgtrain: warning: " << w << "\n";
  nlohmann::json out{{"dataset", a.datasets.size() == 1 ? nlohmann::json(a.datasets[0]) : nlohmann::json(a.datasets)},
                     {"samples_total", src.samples().size()},
                     {"envs", src.envs()},
                     {"routemap_set", src.routemap_set()},
                     {"warnings", src.warnings()},
                     {"shape", {src.channels(), o.image_height, o.image_width}},
                     {"samples", nlohmann::json::array()}};
  if (a.batches > 0) {  // what the stage's loader draws: sample::batch_draw with its seed
    train::LoaderOptions lo;
    lo.batch = o.batch;
    lo.seed = train::stage_loader_seed(o.seed, a.stage);
    nlohmann::json batches = nlohmann::json::array();
    for (std::int64_t k = 0; k < a.batches; ++k) batches.push_back(train::batch_samples(src, lo, k));
    out["loader"] = {{"stage", a.stage}, {"seed", lo.seed}, {"batch", o.batch}, {"turn_balance", o.turn_balance}};
    out["batches"] = std::move(batches);
  }
  for (std::int64_t i : a.indices) {
    if (i < 0 || i >= std::int64_t(src.samples().size()))
      throw UsageError("--index " + std::to_string(i) + ": the dataset has " + std::to_string(src.samples().size()) +
                       " training samples (0.." + std::to_string(src.samples().size() - 1) + ")");
    out["samples"].push_back(sample_json(src, std::size_t(i)));
  }
  write_file_atomic(a.output, out.dump() + "\n");
  std::cout << "wrote " << a.indices.size() << " of " << src.samples().size() << " samples"
            << (a.batches > 0 ? " and " + std::to_string(a.batches) + " batches" : std::string()) << " to " << a.output
            << "\n";
}

}  // namespace

void add_samples(CLI::App& app) {
  CLI::App* c = app.add_subcommand("samples",
                                   "write training samples (input tensors, future, mask) as JSON, "
                                   "exactly as a run with these options sees them");
  auto a = std::make_shared<SamplesArgs>();
  c->add_option("--dataset", a->datasets, "dgkit dataset folder; repeat for several, as in training")
      ->required()
      ->allow_extra_args(false);
  c->add_option("-o,--output", a->output, "JSON file to write")->required();
  c->add_option("--index", a->indices, "sample numbers (0-based, in training order), comma-separated")->delimiter(',');
  c->add_option("--batches", a->batches, "also the sample numbers of the first N batches the loader draws");
  c->add_option("--stage", a->stage, "--batches: of this stage's loader (0-based, the method's stage order)")
      ->capture_default_str();
  c->add_option("--preset", a->preset, "preset of the data options (image size, future)")->capture_default_str();
  c->add_option("--config", a->config, "options as a JSON file, or a JSON object inline, applied over the preset");
  a->o_routemaps = c->add_option("--routemaps", a->routemaps, "route-map set, or live (with --map)");
  a->o_map = c->add_option("--map", a->maps, "--routemaps live: OSM or OpenDRIVE map (one, or one per --dataset)")
                 ->allow_extra_args(false);
  a->o_route = c->add_option("--route", a->route, "--routemaps live: route layer");
  c->add_flag("--strict-map", a->strict_map, "--routemaps live: a way referencing a node not in the map is an error");
  a->o_map_cache =
      c->add_option("--map-cache", a->map_cache, "--routemaps live: parsed road graph cache: none, auto or a file");
  c->add_option("--poses", a->poses, "pose set of the dataset");
  c->add_option("--inputs", a->inputs, "camera+route, route, camera or none (docs/dgtrain.md#input-ablations)")
      ->check(CLI::IsMember(train::input_choices()));
  c->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgtrain
