#pragma once
// The options of dgkit.Samples: dgtrain's preset, its config over it, then the keyword
// arguments given (internal to python/src; py_samples.cpp binds them). Through
// train::source_options_of, the one mapping dgtrain uses, a preset gives dgtrain's samples.
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "bindings.hpp"
#include "dgkit/sample/source.hpp"
#include "dgkit/train/options.hpp"

namespace dgkit::python {

using Paths = std::vector<std::filesystem::path>;
using PathOrPaths = std::variant<std::filesystem::path, Paths>;

inline Paths as_list(const PathOrPaths& p) {
  if (const auto* one = std::get_if<std::filesystem::path>(&p)) return {*one};
  return std::get<Paths>(p);
}

template <class T>
using Opt = std::optional<T>;

// The keyword arguments that are fields of dgtrain's TrainOptions too. None: the value of the
// preset with the config over it; with neither, cpu-small's (the defaults Samples always had).
struct Given {
  Opt<int> width, height;
  Opt<std::string> routemaps;
  Opt<PathOrPaths> map;  // live: one for all datasets or one each
  Opt<std::string> route;
  Opt<int> crop_width, crop_height;
  Opt<double> resolution, jitter_heading_deg, jitter_offset_m;
  Opt<std::uint64_t> seed;
  Opt<std::string> poses;
  Opt<bool> camera;
  Opt<double> val_fraction;
  Opt<int> future_points;
  Opt<double> horizon_s, max_gap_s;
  Opt<bool> cache;
  Opt<int> history_points;  // given: kept whatever the kinematics (dgtrain keeps it for "history")
  Opt<double> history_s;
  Opt<std::string> inputs;
  Opt<bool> turn_balance;
  Opt<bool> strict_map;
  Opt<std::filesystem::path> map_cache;  // "none", "auto" or a cache file
};

// dgtrain's --config: a JSON file, or the same object as a dict.
using Config = std::variant<py::dict, std::filesystem::path>;

struct SampleArgs {
  std::vector<std::filesystem::path> paths;  // one or several datasets
  Given given;
  bool all_frames = false, full_future_only = true;
  std::string split = "train";
  std::string image_dtype = "float32";
  Opt<std::string> preset;
  Opt<Config> config;
};

// The preset (cpu-small when None), the config over it, then the keyword arguments given; with
// a preset or config checked as dgtrain checks its options (TrainOptions::check), after them.
// UsageError for an unknown preset, a bad config key or value, DataError for an unreadable file.
train::TrainOptions train_options(const SampleArgs& a);
// dgtrain's mapping of o (train::source_options_of), then what only Samples has: its own checks
// of the values, full_future_only and a history kept without kinematics "history".
sample::SourceOptions source_options(const SampleArgs& a, const train::TrainOptions& o);

}  // namespace dgkit::python
