#pragma once
// What TrainOptions give dgkit::sample (torch-free, dgkit::train_options): dgtrain and the
// Python module's dgkit.Samples(preset=, config=) build their samples from the same mapping,
// so the two cannot drift apart.
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "dgkit/sample/source.hpp"
#include "dgkit/train/options.hpp"

namespace dgkit::train {

// The data options of a model: image size, inputs, route-map set (or live crops), the future,
// the acceleration window and the speed/heading history (with kinematics "history").
// dgtrain trains on DataSource(open_datasets(dirs, o.poses), source_options_of(o)).
sample::SourceOptions source_options_of(const TrainOptions& o);

// A keyword argument of dgkit.Samples (and TrajectoryDataset) that sets a TrainOptions field,
// read as a config file's key is (apply_json). The keyword is the field's name but for the four
// Samples had before it took presets (width, height, resolution, cache).
struct SampleKeyword {
  std::string_view keyword, field;
};
// Every field source_options_of reads, once, in the order docs/python.md lists them.
std::span<const SampleKeyword> sample_keywords();

// dgtrain's --config: the JSON object in `file` applied over o (apply_json). label starts each
// message ("--config run.json"); UsageError for text that is not JSON, an unknown key or a
// wrong type, DataError naming the file when it cannot be read.
void apply_config_file(TrainOptions& o, const std::filesystem::path& file, const std::string& label);

// The value of dgtrain's --config: a JSON object written inline (it starts with '{', as --grid
// takes one; messages start "--config") or a file holding one (apply_config_file, messages
// start "--config FILE").
void apply_config_arg(TrainOptions& o, const std::string& arg);

}  // namespace dgkit::train
