#pragma once
// Checkpoints of dgtrain runs: metadata, writing, reading (internal to train/src).
#include <torch/torch.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dgkit/train/options.hpp"

namespace dgkit::train::detail {

struct Meta {
  std::string method;
  int stage_index = 0;
  std::string stage;
  std::int64_t step = 0;   // steps done within the stage
  std::int64_t total = 0;  // steps done in all stages
  int n_envs = 1;
  nlohmann::json options;
  std::string manifest_sha256;
  nlohmann::json provenance;
  std::vector<std::string> envs;
  nlohmann::json to_json() const;
  static Meta from_json(const nlohmann::json& j);
};

// The bytes of a checkpoint: metadata, every module, the optimisers' states.
std::string save_bytes(const Meta& meta, torch::nn::Module& net, const std::vector<torch::optim::Optimizer*>& opts);
// Throws DataError naming the file when it is missing or not a dgtrain checkpoint.
torch::serialize::InputArchive open_archive(const std::filesystem::path& file);
Meta read_meta(torch::serialize::InputArchive& a, const std::filesystem::path& file);
// The options a checkpoint was trained with (DataError when they do not parse).
TrainOptions options_of(const Meta& m, const std::filesystem::path& file);
// cpu, or cuda when available (UsageError otherwise).
torch::Device device_of(Device d);

}  // namespace dgkit::train::detail
