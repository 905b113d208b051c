// dgtrain samples: the training samples a run would see, as JSON (for checks and the Python
// module's bit-identity test): the same DataSource, options and sample order as training.
#include <iostream>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/train/loader.hpp"
#include "dgkit/train/train.hpp"
#include "overrides.hpp"

namespace dgkit::tools::dgtrain {

namespace {

struct SamplesArgs {
  std::vector<std::string> datasets;
  std::string output, preset = train::kDefaultPreset, config;
  std::vector<std::int64_t> indices;
  std::int64_t batches = 0;
  std::size_t stage = 0;
  Overrides given;  // the data flags, dgtrain METHOD's (overrides.hpp)
};

train::TrainOptions options_of(const SamplesArgs& a) {
  train::TrainOptions o = train::preset(a.preset);
  if (!a.config.empty()) train::apply_config_arg(o, a.config);
  apply(a.given, o);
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
  add_data_overrides(c, a->given);
  c->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgtrain
