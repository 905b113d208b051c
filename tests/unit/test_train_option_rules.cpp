// TrainOptions' rules and name tables (dgkit::train_options, torch-free): each numeric field's
// range gives one message naming the field, its value and the rule; the options that take a
// name read them from one table (JSON, config files, dgtrain's flags and dgkit.Samples alike).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "dgkit/core/error.hpp"
#include "dgkit/train/options.hpp"

using namespace dgkit;
using namespace dgkit::train;

namespace {

// The message check() gives for the options of JSON `j` over the cpu preset.
std::string message_for(const nlohmann::json& j) {
  TrainOptions o = preset("cpu");
  o.method = "ours";
  apply_json(o, j, "test");
  return o.check();
}

}  // namespace

TEST(TrainOptionRules, EachRangeNamesTheFieldItsValueAndTheRule) {
  EXPECT_EQ(message_for(nlohmann::json::object()), "");
  EXPECT_EQ(message_for({{"batch", 0}}), "batch = 0: must be >= 1");
  EXPECT_EQ(message_for({{"lr", 0.0}}), "lr = 0: must be > 0");
  EXPECT_EQ(message_for({{"latent_tol", 1.0}}), "latent_tol = 1: must be in [0, 1)");
  EXPECT_EQ(message_for({{"mirror", 1.5}}), "mirror = 1.5: must be in [0, 1]");
  EXPECT_EQ(message_for({{"threads", -1}}), "threads = -1: must be >= 0 (0 = all cores)");
  EXPECT_EQ(message_for({{"gan_steps", -2}}), "gan_steps = -2: must be >= -1 (-1 = steps)");
  EXPECT_EQ(message_for({{"gan_steps", -1}}), "");  // -1: the main stage's steps
  EXPECT_EQ(message_for({{"decoder_width", 1}}), "decoder_width = 1: must be >= 2");
  EXPECT_EQ(message_for({{"critic_width", 0}}), "critic_width = 0: must be >= 1");
  EXPECT_EQ(message_for({{"dist_scale_m", -25.0}}), "dist_scale_m = -25: must be > 0");
  EXPECT_EQ(message_for({{"rip_lr", 0.0}}), "rip_lr = 0: must be > 0");
  EXPECT_EQ(message_for({{"jitter_heading_deg", 181.0}}), "jitter_heading_deg = 181: must be in [0, 180]");
  // Each field of a formerly grouped rule is named alone.
  EXPECT_EQ(message_for({{"gp_weight", -1.0}}), "gp_weight = -1: must be >= 0");
  EXPECT_EQ(message_for({{"diva_zx_dim", 0}}), "diva_zx_dim = 0: must be >= 1");
  // A value that is no number (NaN comes from code, not from JSON) breaks every range.
  TrainOptions o = preset("cpu");
  o.lambda = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.check().rfind("lambda = ", 0), 0u) << o.check();
  EXPECT_NE(o.check().find(": must be >= 0"), std::string::npos) << o.check();
  // The first broken rule is the message, in the table's order.
  EXPECT_EQ(message_for({{"batch", 0}, {"threads", -1}}), "batch = 0: must be >= 1");
}

TEST(TrainOptionRules, NamedOptionsReadTheirTableEverywhere) {
  TrainOptions o;
  apply_json(o, {{"inputs", "route+camera"}, {"route", "snapped"}}, "test");
  EXPECT_EQ(o.inputs, Inputs::kCameraRoute);           // the alias reads as its canonical value ...
  EXPECT_EQ(to_json(o).at("inputs"), "camera+route");  // ... and is written so
  EXPECT_EQ(o.route, map::RouteSource::kSnapped);
  EXPECT_EQ(to_json(o).at("route"), "snapped");
  EXPECT_TRUE(o.uses_camera());
  EXPECT_TRUE(o.uses_route());
  try {
    apply_json(o, {{"route", "shortest"}}, "test");
    FAIL() << "route = shortest was taken";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "route = shortest: expected none, gt-future, graph or snapped");
  }
  // Every name of every value round-trips through JSON.
  for (const auto& name : kInputsNames.names()) {
    TrainOptions r;
    apply_json(r, {{"inputs", name}}, "test");
    EXPECT_EQ(to_json(r).at("inputs"), name);
  }
}

TEST(TrainOptionRules, PresetsAreOneTable) {
  const auto ps = presets();
  ASSERT_EQ(ps.size(), 3u);
  EXPECT_STREQ(ps.front().name, kDefaultPreset);
  for (const auto& p : ps) {
    const TrainOptions o = preset(p.name);
    EXPECT_EQ(o.preset, p.name);
    EXPECT_EQ(o.check(), "") << p.name;
    EXPECT_NE(std::string(p.summary), "");
  }
  EXPECT_EQ(to_json(preset(kDefaultPreset)), to_json(TrainOptions{}));
  try {
    preset("gpu-huge");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "--preset: unknown preset 'gpu-huge' (known: cpu-small, cpu, paper)");
  }
}
