#pragma once
// The flags that set TrainOptions fields, each bound once to its field: dgtrain METHOD and
// dgtrain samples take the data options under the same names, values and rules.
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "../common/cli.hpp"
#include "dgkit/train/options.hpp"

namespace dgkit::tools::dgtrain {

// What the flags given on a command line do to the options, in order: over the preset and the
// config file (apply()).
using Overrides = std::vector<std::function<void(train::TrainOptions&)>>;

// A flag that sets one field when given; an option enum takes its table's names
// (train::names_of) and a wrong one is a usage error listing them.
template <class T>
CLI::Option* add_override(CLI::App* c, Overrides& given, const std::string& flag, T train::TrainOptions::*field,
                          const std::string& help) {
  const auto set = [&given, field](const T& v) {
    given.push_back([field, v](train::TrainOptions& o) { o.*field = v; });
  };
  if constexpr (std::is_enum_v<T>)
    return add_enum_function(c, flag, train::names_of(T{}), set, help);
  else
    return c->add_option_function<T>(flag, set, help);
}

// The data options, what a sample is made of: --routemaps, --map, --strict-map, --map-cache,
// --route, --jitter-heading, --jitter-offset, --poses, --inputs, --kinematics.
void add_data_overrides(CLI::App* c, Overrides& given);

void apply(const Overrides& given, train::TrainOptions& o);

}  // namespace dgkit::tools::dgtrain
