// dgkit::train_options without LibTorch: what each preset and option gives dgkit::sample
// (train::source_options_of, the mapping dgtrain and dgkit.Samples share) and dgtrain's config
// files (train::apply_config_file).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "dgkit/core/error.hpp"
#include "dgkit/train/sample_options.hpp"

using namespace dgkit;

namespace {

// The fields every preset maps the same way, with their in-class defaults.
void expect_common(const sample::SourceOptions& so) {
  EXPECT_EQ(so.routemaps, "");
  EXPECT_TRUE(so.camera);
  EXPECT_TRUE(so.route);
  EXPECT_TRUE(so.cache_images);
  EXPECT_TRUE(so.turn_balance);  // on in every preset, off in SourceOptions' own default
  EXPECT_EQ(so.val_fraction, 0.0);
  EXPECT_EQ(so.accel_window_s, 0.5);
  EXPECT_EQ(so.future.points, 16);
  EXPECT_EQ(so.future.horizon_s, 3.0);
  EXPECT_EQ(so.future.max_gap_s, 0.3);
  EXPECT_TRUE(so.full_future_only);
  EXPECT_FALSE(so.live_routemaps());
  EXPECT_TRUE(so.maps.empty());
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(TrainSampleOptions, EachPresetGivesItsImageSizeAndKinematics) {
  const sample::SourceOptions small = train::source_options_of(train::preset("cpu-small"));
  expect_common(small);
  EXPECT_EQ(small.width, 100);
  EXPECT_EQ(small.height, 50);
  EXPECT_EQ(small.history_points, 0);  // kinematics "speed": no history kept
  const sample::SourceOptions cpu = train::source_options_of(train::preset("cpu"));
  expect_common(cpu);
  EXPECT_EQ(cpu.width, 64);
  EXPECT_EQ(cpu.height, 32);
  EXPECT_EQ(cpu.history_points, 8);  // kinematics "history"
  EXPECT_EQ(cpu.history_s, 1.0);
  const sample::SourceOptions paper = train::source_options_of(train::preset("paper"));
  expect_common(paper);
  EXPECT_EQ(paper.width, 400);
  EXPECT_EQ(paper.height, 200);
  EXPECT_EQ(paper.history_points, 0);
  EXPECT_EQ(paper.channels(), 6);
}

TEST(TrainSampleOptions, DataFieldsMapOneToOne) {
  train::TrainOptions o;
  o.image_width = 72;
  o.image_height = 36;
  o.routemaps = "icp-set";
  o.future_points = 8;
  o.horizon_s = 2.0;
  o.max_gap_s = 0.2;
  o.cache_images = false;
  o.turn_balance = false;
  o.val_fraction = 0.25;
  o.accel_window_s = 1.0;
  o.history_points = 4;  // kept only with kinematics "history"
  o.history_s = 2.0;
  sample::SourceOptions so = train::source_options_of(o);
  EXPECT_EQ(so.width, 72);
  EXPECT_EQ(so.height, 36);
  EXPECT_EQ(so.routemaps, "icp-set");
  EXPECT_EQ(so.future.points, 8);
  EXPECT_EQ(so.future.horizon_s, 2.0);
  EXPECT_EQ(so.future.max_gap_s, 0.2);
  EXPECT_FALSE(so.cache_images);
  EXPECT_FALSE(so.turn_balance);
  EXPECT_EQ(so.val_fraction, 0.25);
  EXPECT_EQ(so.accel_window_s, 1.0);
  EXPECT_EQ(so.history_points, 0);
  o.kinematics = train::Kinematics::kHistory;
  so = train::source_options_of(o);
  EXPECT_EQ(so.history_points, 4);
  EXPECT_EQ(so.history_s, 2.0);
}

// dgkit.Samples' keywords: each names a field of the one field list, once.
TEST(TrainSampleOptions, SampleKeywordsAreFieldsOnce) {
  const auto& fields = train::field_names();
  std::set<std::string_view> keywords, targets;
  for (const auto& k : train::sample_keywords()) {
    EXPECT_NE(std::find(fields.begin(), fields.end(), std::string(k.field)), fields.end()) << k.field;
    EXPECT_TRUE(keywords.insert(k.keyword).second) << k.keyword;
    EXPECT_TRUE(targets.insert(k.field).second) << k.field;
  }
  EXPECT_EQ(fields.size(), train::to_json(train::TrainOptions{}).size());
  for (const char* f : {"image_width", "routemaps", "future_points", "kinematics", "history_points", "turn_balance"})
    EXPECT_TRUE(targets.count(f)) << f;
}

TEST(TrainSampleOptions, InputsSelectCameraAndRoute) {
  train::TrainOptions o;
  const auto flags = [&](const std::string& inputs) {
    EXPECT_TRUE(train::kInputsNames.parse(inputs, o.inputs)) << inputs;
    const sample::SourceOptions so = train::source_options_of(o);
    return std::pair{so.camera, so.route};
  };
  EXPECT_EQ(flags("camera+route"), std::pair(true, true));
  EXPECT_EQ(flags("route+camera"), std::pair(true, true));
  EXPECT_EQ(flags("route"), std::pair(false, true));
  EXPECT_EQ(flags("camera"), std::pair(true, false));
  EXPECT_EQ(flags("none"), std::pair(false, false));
}

TEST(TrainSampleOptions, LiveCropsTakeTheMapRouteCropJitterAndSeed) {
  train::TrainOptions o;
  o.routemaps = "live";
  o.map = {"/maps/a.osm"};
  o.route = map::RouteSource::kSnapped;
  o.crop_width = 300;
  o.crop_height = 150;
  o.crop_resolution = 0.25;
  o.jitter_heading_deg = 90.0;
  o.jitter_offset_m = 1.5;
  o.seed = 7;
  sample::SourceOptions so = train::source_options_of(o);
  ASSERT_TRUE(so.live_routemaps());
  EXPECT_EQ(so.live.map, "/maps/a.osm");
  EXPECT_EQ(so.live.route.source, map::RouteSource::kSnapped);
  EXPECT_EQ(so.live.crop.width, 300);
  EXPECT_EQ(so.live.crop.height, 150);
  EXPECT_EQ(so.live.crop.resolution, 0.25);
  EXPECT_DOUBLE_EQ(so.live.jitter_heading_rad, std::numbers::pi / 2);
  EXPECT_EQ(so.live.jitter_offset_m, 1.5);
  EXPECT_EQ(so.live.seed, 7u);
  EXPECT_TRUE(so.maps.empty());  // one map: live.map for every dataset
  o.map.push_back("/maps/b.xodr");
  so = train::source_options_of(o);
  EXPECT_EQ(so.maps, (std::vector<std::filesystem::path>{"/maps/a.osm", "/maps/b.xodr"}));
  o.inputs = train::Inputs::kCamera;  // no route map read: the live options are not set up
  so = train::source_options_of(o);
  EXPECT_FALSE(so.live_routemaps());
  EXPECT_EQ(so.live.map, "");
}

TEST(TrainSampleOptions, ConfigFileGoesOverThePreset) {
  const auto file = write_temp("dgkit_train_config_ok.json", R"({"image_width": 80, "kinematics": "speed"})");
  train::TrainOptions o = train::preset("cpu");
  train::apply_config_file(o, file, "--config ok.json");
  EXPECT_EQ(o.image_width, 80);
  EXPECT_EQ(o.image_height, 32);  // the preset's
  EXPECT_EQ(train::source_options_of(o).history_points, 0);
  std::filesystem::remove(file);
}

TEST(TrainSampleOptions, BadConfigFilesNameTheFileAndKey) {
  train::TrainOptions o;
  const auto message = [&](const std::string& text) {
    const auto file = write_temp("dgkit_train_config_bad.json", text);
    std::string what;
    try {
      train::apply_config_file(o, file, "--config bad.json");
    } catch (const UsageError& e) {
      what = e.what();
    }
    std::filesystem::remove(file);
    return what;
  };
  EXPECT_EQ(message(R"({"image_wdth": 80})"), "--config bad.json: unknown option 'image_wdth'");
  EXPECT_EQ(message(R"({"image_width": "x"})"),
            "--config bad.json: option 'image_width': wrong type or out of range (\"x\")");
  EXPECT_EQ(message("[1]"), "--config bad.json: expected a JSON object of options");
  EXPECT_EQ(message("{").rfind("--config bad.json: not valid JSON (", 0), 0u);
  const auto missing = std::filesystem::temp_directory_path() / "dgkit_train_config_missing.json";
  EXPECT_THROW(train::apply_config_file(o, missing, "--config missing.json"), DataError);
}
