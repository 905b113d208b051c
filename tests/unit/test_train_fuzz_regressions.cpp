// The fuzz_train_config inputs that once failed (tests/fixtures/fuzz/train_config/), replayed
// through the same entry point as tests/unit/test_fuzz_regressions.cpp (here: this binary links
// dgkit::train). Run under the asan preset for UBSan's view.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "../../fuzz/fuzz_targets_train.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/train/options.hpp"

namespace fs = std::filesystem;

TEST(FuzzRegressions, TrainConfig) {
  const fs::path dir = fs::path(DGKIT_SOURCE_DIR) / "tests/fixtures/fuzz/train_config";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(dgkit::fuzz::train_config(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    ++n;
  }
  EXPECT_GE(n, 2);
}

// Numbers that do not fit the option's type are refused, not converted (1e300 into an int was
// undefined behaviour, 2.5 steps became 2, seed -1 became 2^64 - 1).
TEST(FuzzRegressions, TrainConfigNumbersMustFit) {
  using dgkit::train::apply_json;
  dgkit::train::TrainOptions o;
  for (const char* bad : {R"({"batch": 1e300})", R"({"batch": 2.5})", R"({"seed": -1})", R"({"steps": 1e19})",
                          R"({"encoder_channels": [8, 1e10]})", R"({"cache_images": 1})"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(apply_json(o, nlohmann::json::parse(bad), "cfg.json"), dgkit::UsageError);
  }
  apply_json(o, nlohmann::json::parse(R"({"lr": 1, "steps": 7, "seed": 18446744073709551615})"), "cfg.json");
  EXPECT_DOUBLE_EQ(o.lr, 1.0);
  EXPECT_EQ(o.steps, 7);
  EXPECT_EQ(o.seed, 18446744073709551615ULL);
}
