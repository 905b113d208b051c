#pragma once
// The options of dgkit.Samples: dgtrain's preset, its config over it, then the keyword
// arguments given (internal to python/src; py_samples.cpp binds them). Through
// train::source_options_of, the one mapping dgtrain uses, a preset gives dgtrain's samples.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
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

// The keyword arguments given that set TrainOptions fields (train::sample_keywords: the
// keyword and its value as JSON, in the order given), and camera. A keyword not given (or None)
// keeps the value of the preset with the config over it; with neither, cpu-small's (the
// defaults Samples always had).
struct Given {
  struct Field {
    std::string keyword;
    std::string_view field;  // of train::sample_keywords
    nlohmann::json value;
  };
  std::vector<Field> fields;
  Opt<bool> camera;
  const nlohmann::json* find(std::string_view keyword) const {
    for (const auto& f : fields)
      if (f.keyword == keyword) return &f.value;
    return nullptr;
  }
};

// The keyword arguments of kwargs: each a train::sample_keywords entry (UsageError naming the
// keyword otherwise, or a value that is not a bool, number, string, path or list of them).
Given given_of(const py::kwargs& kwargs);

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
