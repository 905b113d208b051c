#pragma once
// Training and prediction entry points (torch-free interface; the work is in train/src).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dgkit/sample/source.hpp"
#include "dgkit/train/options.hpp"
#include "dgkit/train/sample_options.hpp"  // source_options_of: the data options of a model

namespace dgkit::train {

// Process-wide settings LibTorch needs to run fast here (docs/dgtrain.md): glibc malloc
// keeps freed memory (mallopt M_MMAP_MAX 0, M_TRIM_THRESHOLD -1) and the intra-op thread
// count. Call once at start-up, before any tensor exists.
void init_runtime(int threads);
void set_threads(int threads);  // 0 = hardware concurrency

// Data-parallel set-up, torchrun style. world == 1: single process.
struct DistOptions {
  int rank = 0, world = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  std::string file_store;  // when set, a c10d FileStore at this path instead of a TCPStore
  // RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT (and DGKIT_FILE_STORE) from the environment.
  static DistOptions from_env();
};

struct RunOptions {
  // The datasets trained on, at least one (several: docs/dgtrain.md#several-datasets).
  std::vector<std::filesystem::path> datasets;
  std::filesystem::path run_dir;
  bool resume = false;                 // continue from run_dir/last.pt
  std::int64_t stop_after = -1;        // testing: stop (as if killed) after this many steps in total
  bool progress = false;               // progress bar on stderr
  std::string provenance_json = "{}";  // the tool's provenance (command line, version)
  DistOptions dist;
  std::function<void(const std::string&)> warn;  // warnings (default: none)
  std::function<void(const std::string&)> info;  // one line per stage (default: none)
};

struct RunResult {
  std::filesystem::path model;  // run_dir/model.pt (final) or empty when stopped early
  std::int64_t steps = 0;       // steps done in total (all stages)
  double last_loss = 0.0;
  double step_seconds = 0.0;  // mean step time
  double wait_share = 0.0;    // loader wait / step time
  bool stopped_early = false;
  // The finished model in eval mode on its training samples (what predict() writes for them):
  // the training risk and the ADE in metres; also the last line of metrics.jsonl.
  double eval_risk = 0.0;
  double eval_ade_m = 0.0;
  // Validation (val_fraction > 0): ADE of the final model on the held-out frames, else -1.
  double val_ade_m = -1.0;
};

// Trains opts.method on the dataset; writes run_dir/{config.json, metrics.jsonl, last.pt,
// model.pt, decoder.pt, cache/}. Throws UsageError / DataError with actionable messages.
RunResult run_training(const TrainOptions& opts, const RunOptions& run);

struct PredictOptions {
  std::filesystem::path model;
  std::filesystem::path dataset;
  std::string poses;  // pose set of the dataset to predict on ("" = frames.csv's poses)
  // Live route maps: the map of this dataset; "" = the model's own when it was trained with
  // one map (a model trained on several datasets with a map each needs it).
  std::filesystem::path map;
  std::string map_cache;  // live: the parsed-graph cache (none, auto, a file); "" = the model's own
  int batch = 32;
  int threads = 0;
  Device device = Device::kCpu;
};

struct PredictedTrajectory {
  std::string sequence;
  std::int64_t index = 0;
  std::vector<double> t, x, y;  // query times (s) and ego-frame positions (m)
};

// Predicts every frame of the dataset at the model's query times.
std::vector<PredictedTrajectory> predict(const PredictOptions& opts,
                                         const std::function<void(const std::string&)>& warn = {});

// A dataset read for training or prediction (checksums not verified) with a pose set applied;
// check_images false: a referenced image need not exist (a model that reads no camera image).
std::shared_ptr<Dataset> open_dataset(const std::filesystem::path& dir, const std::string& poses,
                                      bool check_images = true);
// Several, in order; UsageError when none is given or one is given twice.
std::vector<std::shared_ptr<const Dataset>> open_datasets(const std::vector<std::filesystem::path>& dirs,
                                                          const std::string& poses, bool check_images = true);

// Reads a checkpoint's metadata (JSON text: method, stage, step, options, dgkit version,
// dataset manifest hash).
std::string checkpoint_meta(const std::filesystem::path& ckpt);

// SHA-256 over the raw bytes of a checkpoint's parameters and buffers whose name starts with
// prefix ("dec0." = the decoder, "enc0." = the encoder, "" = all), in name order. Equal
// digests mean bit-identical weights.
std::string parameters_digest(const std::filesystem::path& ckpt, const std::string& prefix);

}  // namespace dgkit::train
