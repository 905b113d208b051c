// dgtrain: train the paper's method and its baselines on a dgkit dataset (docs/dgtrain.md).
//   dgtrain <method> --dataset DIR -o RUN_DIR [--preset NAME] [--config FILE] [--steps N] ...
//   dgtrain predict --model RUN_DIR/model.pt --dataset DIR -o PRED.csv
//   dgtrain info CKPT
#include <fstream>
#include <iostream>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/train/train.hpp"

namespace dgkit::tools::dgtrain {

namespace {

// Flags that override the preset and the config file only when given.
struct Overrides {
  std::string preset = "cpu-small";
  std::string config;
  std::int64_t steps = 0, gan_steps = 0, pretrain_steps = 0;
  std::uint64_t seed = 0;
  int threads = 0, batch = 0, loader_threads = 0, latent_steps = 0;
  double lr = 0, lambda = 0;
  std::string device, routemaps, poses, norm, route;
  std::vector<std::string> maps;
  double jitter_heading = 0, jitter_offset = 0;
  CLI::Option *o_steps = nullptr, *o_gan = nullptr, *o_pre = nullptr, *o_seed = nullptr,
              *o_threads = nullptr, *o_batch = nullptr, *o_lr = nullptr, *o_lambda = nullptr,
              *o_device = nullptr, *o_routemaps = nullptr, *o_loader = nullptr, *o_norm = nullptr,
              *o_latent = nullptr, *o_poses = nullptr, *o_map = nullptr, *o_route = nullptr,
              *o_jitter_heading = nullptr, *o_jitter_offset = nullptr;
};

struct TrainArgs {
  std::string method;
  train::RunOptions run;
  std::vector<std::string> datasets;
  std::string output;
  bool resume = false;
  std::int64_t stop_after = -1;
  Overrides ov;
};

train::TrainOptions effective(const TrainArgs& a) {
  train::TrainOptions o = train::preset(a.ov.preset);
  if (!a.ov.config.empty()) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(a.ov.config));
    } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
      throw UsageError("--config " + a.ov.config + ": not valid JSON (" + e.what() + ")");
    }
    train::apply_json(o, j, "--config " + a.ov.config);
  }
  o.method = a.method;
  const auto& v = a.ov;
  if (v.o_steps->count()) o.steps = v.steps;
  if (v.o_gan->count()) o.gan_steps = v.gan_steps;
  if (v.o_pre->count()) o.pretrain_steps = v.pretrain_steps;
  if (v.o_seed->count()) o.seed = v.seed;
  if (v.o_threads->count()) o.threads = v.threads;
  if (v.o_batch->count()) o.batch = v.batch;
  if (v.o_lr->count()) o.lr = v.lr;
  if (v.o_lambda->count()) o.lambda = v.lambda;
  if (v.o_device->count()) o.device = v.device;
  if (v.o_routemaps->count()) o.routemaps = v.routemaps;
  if (v.o_poses->count()) o.poses = v.poses;
  if (v.o_map->count()) {  // stored absolute: predict runs elsewhere
    o.map.clear();
    for (const auto& m : v.maps) o.map.push_back(std::filesystem::absolute(m).string());
  }
  if (v.o_route->count()) o.route = v.route;
  if (v.o_jitter_heading->count()) o.jitter_heading_deg = v.jitter_heading;
  if (v.o_jitter_offset->count()) o.jitter_offset_m = v.jitter_offset;
  if (v.o_loader->count()) o.loader_threads = v.loader_threads;
  if (v.o_norm->count()) o.norm = v.norm;
  if (v.o_latent->count()) o.latent_steps = v.latent_steps;
  if (std::string e = o.check(); !e.empty()) throw UsageError(e);
  return o;
}

void warn(const std::string& s) { std::cerr << "dgtrain: warning: " << s << "\n"; }

void add_method(CLI::App& app, const train::MethodInfo& m) {
  CLI::App* c = app.add_subcommand(m.name, m.summary);
  auto a = std::make_shared<TrainArgs>();
  a->method = m.name;
  c->add_option("--dataset", a->datasets,
                "dgkit dataset folder (dgconvert output); repeat to train on several (environments stay distinct)")
      ->required()->allow_extra_args(false);
  c->add_option("-o,--output", a->output, "run folder: config.json, metrics.jsonl, checkpoints, model.pt")->required();
  c->add_option("--preset", a->ov.preset, "cpu-small (tests, seconds), cpu (2 cores, minutes) or paper (the published network)")
      ->capture_default_str();
  c->add_option("--config", a->ov.config, "JSON file of options (docs/dgtrain.md), applied over the preset");
  auto& v = a->ov;
  v.o_steps = c->add_option("--steps", v.steps, "steps of the main stage (and of gan/pretrain unless set)");
  v.o_gan = c->add_option("--gan-steps", v.gan_steps, "steps of stage 1 (ours, latent-irmv1)");
  v.o_pre = c->add_option("--pretrain-steps", v.pretrain_steps, "steps of the encoder pre-training (ours)");
  v.o_latent = c->add_option("--latent-steps", v.latent_steps, "Adam iterations per latent batch (stage 2)");
  v.o_seed = c->add_option("--seed", v.seed, "seed of initialisation, sampling and batches");
  v.o_threads = c->add_option("--threads", v.threads, "torch threads (0 = all cores)");
  v.o_loader = c->add_option("--loader-threads", v.loader_threads, "data loading threads");
  v.o_batch = c->add_option("--batch", v.batch, "samples per step (split over environments)");
  v.o_lr = c->add_option("--lr", v.lr, "Adam learning rate");
  v.o_lambda = c->add_option("--lambda", v.lambda, "NIRM / IRMv1 penalty weight");
  v.o_device = c->add_option("--device", v.device, "cpu or cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  v.o_routemaps = c->add_option("--routemaps", v.routemaps,
                                "route-map set (default: the only one), or live: crops drawn at load time from --map");
  v.o_map = c->add_option("--map", v.maps,
                          "--routemaps live: OSM (.osm, .osm.bz2, .pbf) or OpenDRIVE (.xodr) map the crops are drawn "
                          "from; one for all datasets or one per --dataset, in order")
                  ->allow_extra_args(false);
  v.o_route = c->add_option("--route", v.route, "--routemaps live: route layer none, gt-future, graph or snapped (default graph)");
  v.o_jitter_heading = c->add_option("--jitter-heading", v.jitter_heading,
                                     "--routemaps live: turn each training crop by U(-D, D) degrees");
  v.o_jitter_offset = c->add_option("--jitter-offset", v.jitter_offset,
                                    "--routemaps live: move each training crop by U(-M, M) m along and across");
  v.o_poses = c->add_option("--poses", v.poses, "pose set of the dataset (e.g. icp from dgalign map; default: frames.csv)");
  v.o_norm = c->add_option("--norm", v.norm, "encoder normalisation: batch, group or none");
  c->add_flag("--resume", a->resume, "continue the run in --output from its last checkpoint");
  c->add_option("--stop-after", a->stop_after, "stop after N steps in total, as if killed (testing)")
      ->group("");
  c->callback([a] {
    const train::TrainOptions o = effective(*a);
    train::RunOptions r;
    r.datasets.assign(a->datasets.begin(), a->datasets.end());
    r.run_dir = a->output;
    r.resume = a->resume;
    r.stop_after = a->stop_after;
    r.progress = Progress::stderr_is_terminal();
    r.provenance_json = provenance(train::to_json(o)).dump();
    r.dist = train::DistOptions::from_env();
    r.warn = warn;
    r.info = [](const std::string& s) { std::cout << s << "\n" << std::flush; };
    const auto res = train::run_training(o, r);
    if (r.dist.rank != 0) return;
    if (res.stopped_early) {
      std::cout << "dgtrain " << o.method << ": stopped after " << res.steps << " steps; continue with --resume\n";
      return;
    }
    std::cout << "dgtrain " << o.method << ": " << res.steps << " steps, last loss " << res.last_loss
              << ", model " << res.model.string() << "\n";
    std::cout << "eval mode on the training frames: risk " << res.eval_risk << ", ADE " << res.eval_ade_m << " m";
    if (res.val_ade_m >= 0) std::cout << "; validation ADE " << res.val_ade_m << " m";
    std::cout << "\n";
  });
}

}  // namespace

int main(int argc, char** argv) {
  train::init_runtime(0);
  CLI::App app{"dgtrain: train trajectory generators for domain generalisation (docs/dgtrain.md)", "dgtrain"};
  app.set_version_flag("--version", kVersion);
  for (const auto& m : train::methods()) add_method(app, m);
  add_predict(app);
  add_info(app);
  add_samples(app);
  app.require_subcommand(1);
  return run_app(app, argc, argv);
}

}  // namespace dgkit::tools::dgtrain

int main(int argc, char** argv) { return dgkit::tools::dgtrain::main(argc, argv); }
