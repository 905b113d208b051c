// dgtrain METHOD --dataset DIR -o RUN_DIR [--preset NAME] [--config FILE] [--steps N] ...:
// one subcommand per training method (train::methods()).
#include <filesystem>
#include <iostream>

#include "../common/cli.hpp"
#include "commands.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/train/train.hpp"
#include "overrides.hpp"
#include "seeds.hpp"
#include "select.hpp"

namespace dgkit::tools::dgtrain {

namespace {

// The preset, the config file over it, then each flag that was given over both.
struct TrainArgs {
  std::string method;
  std::vector<std::string> datasets;
  std::string output;
  bool resume = false;
  bool no_progress = false;
  std::int64_t stop_after = -1;
  std::string preset = train::kDefaultPreset;
  std::string config;
  std::vector<std::uint64_t> seeds;  // --seeds: one run per seed under output/seed-<N>
  std::string select;                // --select RULE: a grid of runs scored by a model-selection rule
  std::string grid;                  // --grid JSON (inline, or a file)
  std::vector<std::string> oracle;   // --oracle DATASET: the test domains of --select oracle
  Overrides given;                   // one per override flag on the command line
};

train::TrainOptions effective(const TrainArgs& a) {
  train::TrainOptions o = train::preset(a.preset);
  if (!a.config.empty()) train::apply_config_arg(o, a.config);
  o.method = a.method;
  apply(a.given, o);
  throw_if_invalid(o.check());
  return o;
}

void add_overrides(CLI::App* c, TrainArgs& a) {
  using O = train::TrainOptions;
  add_override(c, a.given, "--steps", &O::steps, "steps of the main stage (and of gan/pretrain unless set)");
  add_override(c, a.given, "--gan-steps", &O::gan_steps, "steps of stage 1 (ours, latent-irmv1)");
  add_override(c, a.given, "--pretrain-steps", &O::pretrain_steps, "steps of the encoder pre-training (ours)");
  add_override(c, a.given, "--latent-steps", &O::latent_steps, "Adam iterations per latent batch (stage 2)");
  CLI::Option* seed = add_override(c, a.given, "--seed", &O::seed, "seed of initialisation, sampling and batches");
  c->add_option("--seeds", a.seeds,
                "train one run per seed, one after the other, in RUN_DIR/seed-<N> (comma-separated, e.g. 1,2,3)")
      ->delimiter(',')
      ->excludes(seed);
  add_override(c, a.given, "--threads", &O::threads, "torch threads (0 = all cores)");
  add_override(c, a.given, "--loader-threads", &O::loader_threads, "data loading threads");
  add_override(c, a.given, "--batch", &O::batch, "samples per step (split over environments)");
  add_override(c, a.given, "--lr", &O::lr, "Adam learning rate");
  add_override(c, a.given, "--lambda", &O::lambda, "NIRM / IRMv1 penalty weight (the authors' scale: risk in metres²)");
  add_override(c, a.given, "--device", &O::device, "where torch runs");
  add_override(c, a.given, "--norm", &O::norm, "encoder normalisation");
  add_data_overrides(c, a.given);
}

// "cpu-small (tests, seconds), cpu (2 cores, minutes) or paper (the published network)"
std::string preset_help() {
  const auto ps = train::presets();
  std::string s;
  for (std::size_t i = 0; i < ps.size(); ++i)
    s += std::string(i == 0 ? "" : i + 1 == ps.size() ? " or " : ", ") + ps[i].name + " (" + ps[i].summary + ")";
  return s;
}

void warn(const std::string& s) { std::cerr << "dgtrain: warning: " << s << "\n"; }

// One run into run_dir; false when it stopped early (--stop-after).
bool run_one(const TrainArgs& a, const train::TrainOptions& o, const std::filesystem::path& run_dir, bool resume) {
  train::RunOptions r;
  r.datasets.assign(a.datasets.begin(), a.datasets.end());
  r.run_dir = run_dir;
  r.resume = resume;
  r.stop_after = a.stop_after;
  r.progress = !a.no_progress && Progress::stderr_is_terminal();
  r.provenance_json = provenance(train::to_json(o)).dump();
  r.dist = train::DistOptions::from_env();
  r.warn = warn;
  r.info = [](const std::string& s) { std::cout << s << "\n" << std::flush; };
  const auto res = train::run_training(o, r);
  if (r.dist.rank != 0) return !res.stopped_early;
  if (res.stopped_early) {
    std::cout << "dgtrain " << o.method << ": stopped after " << res.steps << " steps; continue with --resume\n";
    return false;
  }
  std::cout << "dgtrain " << o.method << ": " << res.steps << " steps, last loss " << res.last_loss << ", model "
            << res.model.string() << "\n";
  std::cout << "eval mode on the training frames: risk " << res.eval_risk << ", ADE " << res.eval_ade_m << " m";
  if (res.val_ade_m >= 0) std::cout << "; validation ADE " << res.val_ade_m << " m";
  std::cout << "\n";
  return true;
}

// --select RULE --grid JSON: every grid point trained and scored under the rule (select.hpp).
void run_select(const TrainArgs& a, const train::TrainOptions& o) {
  SelectRequest req;
  kSelectRules.parse(a.select, req.rule);  // checked by the flag
  if (a.grid.empty()) throw UsageError("--select needs --grid JSON, e.g. --grid '{\"lambda\": [0, 0.1, 1, 10]}'");
  const std::string text = a.grid.front() == '{' ? a.grid : read_file(a.grid);
  try {
    req.grid = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw UsageError("--grid: not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!a.oracle.empty() && req.rule != SelectRule::kOracle) throw UsageError("--oracle needs --select oracle");
  req.datasets = a.datasets;
  req.oracle = a.oracle;
  req.out = a.output;
  SelectHooks h;
  h.info = [](const std::string& s) { std::cout << s << "\n" << std::flush; };
  h.warn = warn;
  h.progress = !a.no_progress && Progress::stderr_is_terminal();
  h.provenance_json = provenance(train::to_json(o)).dump();
  run_selection(o, req, h);
}

// --seeds: the runs in order, each exactly the single run of its --seed in RUN_DIR/seed-<N>.
// With --resume a seed whose folder has a checkpoint continues from it and one without starts
// (a kill ends the command inside one seed; the later ones never began).
void run(const TrainArgs& a) {
  const train::TrainOptions o = effective(a);
  if (!a.select.empty()) {
    run_select(a, o);
    return;
  }
  if (a.seeds.empty()) {
    run_one(a, o, a.output, a.resume);
    return;
  }
  check_seeds(a.seeds);
  for (std::uint64_t s : a.seeds) {
    train::TrainOptions os = o;
    os.seed = s;
    const auto dir = seed_run_dir(a.output, s);
    std::cout << "seed " << s << ": " << dir.string() << "\n" << std::flush;
    if (!run_one(a, os, dir, a.resume && std::filesystem::exists(dir / "last.pt"))) return;
  }
}

}  // namespace

void add_method(CLI::App& app, const train::MethodInfo& m) {
  CLI::App* c = app.add_subcommand(m.name, m.summary);
  auto a = std::make_shared<TrainArgs>();
  a->method = m.name;
  c->add_option("--dataset", a->datasets,
                "dgkit dataset folder (dgconvert output); repeat to train on several (environments stay distinct)")
      ->required()
      ->allow_extra_args(false);
  c->add_option("-o,--output", a->output,
                "run folder: config.json, metrics.jsonl, checkpoints, model.pt (with --seeds: one seed-<N> run folder "
                "each)")
      ->required();
  c->add_option("--preset", a->preset, preset_help())->capture_default_str();
  c->add_option("--config", a->config,
                "options as a JSON file or a JSON object inline (docs/dgtrain.md), applied over the preset");
  add_overrides(c, *a);
  c->add_option("--select", a->select,
                "model selection over --grid: train-val (held-out share of the training runs), loeo (leave one "
                "training environment out) or oracle (the --oracle test domains: an upper bound only)")
      ->check(CLI::IsMember(kSelectRules.names()))
      ->excludes("--seeds");
  c->add_option("--grid", a->grid, "--select: options to try, a JSON object of lists (inline or a file)");
  c->add_option("--oracle", a->oracle, "--select oracle: a test-domain dataset (repeatable)")->allow_extra_args(false);
  c->add_flag("--resume", a->resume, "continue the run in --output from its last checkpoint");
  c->add_flag("--no-progress", a->no_progress, "no progress bar even on a terminal");
  c->add_option("--stop-after", a->stop_after, "stop after N steps in total, as if killed (testing)")->group("");
  c->callback([a] { run(*a); });
}

}  // namespace dgkit::tools::dgtrain
