#pragma once
// Entry point of the dgtrain config file parser (train/src/options.cpp, torch-free), apart
// from the others so that the torch-linked test binary needs no other layer.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/train/options.hpp"

namespace dgkit::fuzz {

// (10) A dgtrain --config file, as tools/dgtrain/main.cpp reads it: JSON (a syntax error is a
// UsageError there), applied over the preset, checked, and written back as the run's config.
inline void train_config(const std::uint8_t* d, std::size_t n) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(d, d + n);
  } catch (const nlohmann::json::exception&) {  // as the tool: a UsageError there (1e999: out_of_range)
    return;
  }
  try {
    train::TrainOptions o = train::preset("cpu-small");
    train::apply_json(o, j, "--config fuzz.json");
    (void)o.check();
    (void)train::to_json_text(o);
  } catch (const UsageError&) {
  } catch (const DataError&) {}
}

}  // namespace dgkit::fuzz
