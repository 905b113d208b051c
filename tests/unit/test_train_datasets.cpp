// Training on several datasets at once (dgtrain --dataset A --dataset B): every sequence keeps
// its environment, environments stay distinct across datasets, each sample is the one the
// dataset gives alone, and a run records what it trained on.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/train/train.hpp"
#include "test_train_fixture.hpp"

using namespace dgkit;
using namespace dgkit::train;
namespace fs = std::filesystem;
using sample::DataSource;
using sample::SourceOptions;

namespace {

// Dataset A: envs sunny and rain (tiny_train_dataset); dataset B: sunny again and fog.
const fs::path& dataset_a() {
  static const fs::path p = test::tiny_train_dataset("multi-a", 40, true);
  return p;
}
const fs::path& dataset_b() {
  static const fs::path p =
      test::train_dataset_of("multi-b",
                             {test::make_sequence("a", "sunny", 45, 0.1, test::straight(8.0, -0.2)),
                              test::make_sequence("c", "fog", 45, 0.1, test::circle(4.0, 15.0))},
                             true);
  return p;
}

std::shared_ptr<const Dataset> read(const fs::path& p) { return std::make_shared<Dataset>(read_dataset(p)); }

SourceOptions small() {
  SourceOptions so;
  so.width = 32;
  so.height = 16;
  return so;
}

}  // namespace

TEST(TrainDatasets, EachSampleIsItsDatasetsOwnAndEnvironmentsStayDistinct) {
  const DataSource a(read(dataset_a()), small()), b(read(dataset_b()), small());
  const DataSource both(std::vector<std::shared_ptr<const Dataset>>{read(dataset_a()), read(dataset_b())}, small());
  ASSERT_EQ(both.parts(), 2u);
  ASSERT_EQ(both.samples().size(), a.samples().size() + b.samples().size());
  // "sunny" is in both datasets: qualified by each folder's name; rain and fog are unique.
  const std::string fa = dataset_a().filename().string(), fb = dataset_b().filename().string();
  std::vector<std::string> want{fa + "/sunny", fb + "/sunny", "fog", "rain"};
  std::sort(want.begin(), want.end());
  EXPECT_EQ(both.envs(), want);
  const auto env_index = [&](const std::string& label) {
    return int(std::find(both.envs().begin(), both.envs().end(), label) - both.envs().begin());
  };
  EXPECT_EQ(both.sequence_envs(0), (std::vector<int>{env_index(fa + "/sunny"), env_index("rain")}));
  EXPECT_EQ(both.sequence_envs(1), (std::vector<int>{env_index(fb + "/sunny"), env_index("fog")}));
  // Samples: A's in order, then B's; each identical (input planes, future, speed) to the
  // dataset's own DataSource.
  std::vector<std::uint8_t> p1(both.image_bytes()), p2(both.image_bytes());
  const std::size_t k = both.times().size();
  std::vector<float> f1(4 * k), f2(4 * k);
  for (std::size_t i = 0; i < both.samples().size(); ++i) {
    const auto& ref = both.samples()[i];
    const bool in_a = i < a.samples().size();
    const DataSource& alone = in_a ? a : b;
    const std::size_t j = in_a ? i : i - a.samples().size();
    ASSERT_EQ(ref.part, in_a ? 0u : 1u);
    EXPECT_EQ(both.sequence(ref).info.name, alone.sequence(alone.samples()[j]).info.name);
    both.load_planes(i, p1.data());
    alone.load_planes(j, p2.data());
    ASSERT_EQ(p1, p2) << "sample " << i;
    both.load_future(i, f1.data(), f1.data() + 2 * k, f1.data() + 3 * k);
    alone.load_future(j, f2.data(), f2.data() + 2 * k, f2.data() + 3 * k);
    ASSERT_EQ(f1, f2) << "sample " << i;
    EXPECT_EQ(both.speed(i), alone.speed(j));
    const std::string own = alone.envs()[std::size_t(alone.samples()[j].env)];
    EXPECT_EQ(both.envs()[std::size_t(ref.env)], own == "sunny" ? (in_a ? fa : fb) + "/sunny" : own);
  }
  for (std::size_t e = 0; e < both.envs().size(); ++e) EXPECT_FALSE(both.by_env()[e].empty()) << both.envs()[e];
  EXPECT_EQ(both.routemap_set(), "osm");
}

TEST(TrainDatasets, SameFolderNamesAreNumberedAndBadListsAreUsageErrors) {
  // Two datasets whose folders share a name: the qualifier is the position instead.
  const auto root = test::temp_dir("multi-same");
  for (const char* sub : {"x", "y"}) {
    fs::create_directories(root / sub);
    fs::copy(dataset_a(), root / sub / "ds", fs::copy_options::recursive);
  }
  const DataSource both(std::vector<std::shared_ptr<const Dataset>>{read(root / "x" / "ds"), read(root / "y" / "ds")},
                        small());
  EXPECT_EQ(both.envs(),
            (std::vector<std::string>{"dataset1/rain", "dataset1/sunny", "dataset2/rain", "dataset2/sunny"}));
  EXPECT_THROW(open_datasets({dataset_a(), dataset_a()}, ""), UsageError);  // given twice
  EXPECT_THROW(open_datasets({}, ""), UsageError);
  SourceOptions live = small();
  live.routemaps = sample::kLiveRoutemaps;
  live.maps = {"a.osm", "b.osm"};
  EXPECT_THROW(DataSource(std::vector<std::shared_ptr<const Dataset>>{read(dataset_a())}, live), UsageError);
}

TEST(TrainDatasets, OneRunTrainsOnBothAndPredictsEither) {
  TrainOptions o = test::tiny_options("dal");
  o.steps = 3;
  o.batch = 8;
  const auto run = test::temp_dir("multi-run");
  RunOptions r;
  r.datasets = {dataset_a(), dataset_b()};
  r.run_dir = run;
  const RunResult res = run_training(o, r);
  EXPECT_EQ(res.steps, 3);
  const auto cfg = nlohmann::json::parse(read_file(run / "config.json"));
  EXPECT_EQ(cfg["datasets"].size(), 2u);
  EXPECT_FALSE(cfg.contains("dataset"));  // only with one dataset
  EXPECT_EQ(cfg["envs"].size(), 4u);      // the domain head separates four environments
  const auto meta = nlohmann::json::parse(checkpoint_meta(run / "model.pt"));
  EXPECT_EQ(meta["envs"].size(), 4u);
  // Resume refuses another list of datasets (the manifests' digest differs).
  r.datasets = {dataset_b(), dataset_a()};
  r.resume = true;
  EXPECT_THROW(run_training(o, r), UsageError);
  for (const auto& ds : {dataset_a(), dataset_b()}) {
    PredictOptions po;
    po.model = run / "model.pt";
    po.dataset = ds;
    const auto pred = predict(po);
    EXPECT_EQ(pred.size(), read_dataset(ds).sequences.size() * (ds == dataset_a() ? 40u : 45u));
  }
}
