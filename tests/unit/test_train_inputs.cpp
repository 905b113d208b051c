// Input ablations (docs/dgtrain.md#input-ablations): inputs camera+route, route, camera or
// none, and kinematics none. What each reads from disk, the encoder it builds, the rules that
// reject what cannot train, and that the kinematics-only model learns without any image file.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/train/train.hpp"
#include "net.hpp"
#include "test_train_fixture.hpp"

using namespace dgkit;
using namespace dgkit::train;
namespace fs = std::filesystem;

namespace {

std::shared_ptr<Dataset> read_unchecked(const fs::path& dir) {
  ReadOptions ro;
  ro.verify_checksums = false;
  ro.check_images = false;
  return std::make_shared<Dataset>(read_dataset(dir, ro));
}

std::vector<double> column(const fs::path& run, const std::string& key, const std::string& stage) {
  std::vector<double> out;
  std::ifstream in(run / "metrics.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.value("stage", "") == stage && j.contains(key)) out.push_back(j[key].get<double>());
  }
  return out;
}

double mean_of(const std::vector<double>& v, std::size_t lo, std::size_t hi) {
  double s = 0;
  for (std::size_t i = lo; i < hi; ++i) s += v[i];
  return s / double(hi - lo);
}

// ADE (m) of the predictions and of x = v·t over the frames with a whole future.
std::pair<double, double> ade_and_cv(const std::vector<PredictedTrajectory>& preds, const Dataset& d,
                                     const TrainOptions& o) {
  const auto times = query_times({o.future_points, o.horizon_s, o.max_gap_s});
  double model = 0, cv = 0;
  std::size_t n = 0;
  for (const auto& p : preds) {
    const auto& seq = *std::find_if(d.sequences.begin(), d.sequences.end(),
                                    [&](const Sequence& s) { return s.info.name == p.sequence; });
    const auto fut = future_of(seq, std::size_t(p.index), times, o.max_gap_s);
    if (!std::all_of(fut.begin(), fut.end(), [](const FuturePoint& f) { return f.valid; })) continue;
    const double v = seq.frames[std::size_t(p.index)].speed;
    double em = 0, ec = 0;
    for (std::size_t k = 0; k < fut.size(); ++k) {
      em += std::hypot(p.x[k] - fut[k].x, p.y[k] - fut[k].y);
      ec += std::hypot(v * times[k] - fut[k].x, fut[k].y);
    }
    model += em / double(fut.size());
    cv += ec / double(fut.size());
    ++n;
  }
  return {model / double(n), cv / double(n)};
}

}  // namespace

// The encoder of each input set: 6 input channels whenever the route map is read (camera
// channels zero for "route"), 3 for the camera alone, no conv trunk for none; the head's first
// layer takes the trunk's features plus the kinematic inputs (none: 0, speed: 1, history: 1 + 2P).
TEST(TrainInputs, EncoderShapesFollowTheInputs) {
  struct Case {
    std::string inputs, kinematics;
    std::int64_t channels, kin;
  };
  const std::vector<Case> cases = {{"camera+route", "speed", 6, 1}, {"route+camera", "speed", 6, 1},
                                   {"route", "speed", 6, 1},        {"camera", "speed", 3, 1},
                                   {"camera", "none", 3, 0},        {"none", "speed", 0, 1},
                                   {"none", "history", 0, 17},      {"camera+route", "none", 6, 0}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.inputs + " / " + c.kinematics);
    TrainOptions o = test::tiny_options("e2e-nt");
    ASSERT_TRUE(kInputsNames.parse(c.inputs, o.inputs));
    ASSERT_TRUE(kKinematicsNames.parse(c.kinematics, o.kinematics));
    ASSERT_EQ(o.check(), "");
    train::detail::Net net(o, 2);
    const auto& enc = net->enc[0];
    EXPECT_EQ(enc->has_trunk(), c.channels > 0);
    if (c.channels > 0) {
      EXPECT_EQ(enc->convs.at(0)->weight.size(1), c.channels);
      EXPECT_GT(enc->feature_dim(), 0);
    } else {
      EXPECT_TRUE(enc->convs.empty());
      EXPECT_EQ(enc->feature_dim(), 0);
      for (const auto& p : enc->named_parameters()) EXPECT_EQ(p.key().rfind("fc", 0), 0u) << p.key();
    }
    EXPECT_EQ(enc->fc1->weight.size(1), enc->feature_dim() + c.kin);
    // The decoder keeps its speed input (G(t, z, v) is the method's, not an encoder input).
    EXPECT_EQ(net->dec[0]->l1->weight.size(1), o.latent_dim + 2);
  }
}

TEST(TrainInputs, CombinationsThatCannotTrainAreRejectedByName) {
  TrainOptions o = test::tiny_options("e2e-nt");
  for (const std::string bad : {"", "lidar", "camera+camera", "camera+", "+route", "camera+route+x", "none+camera"}) {
    try {
      apply_json(o, nlohmann::json{{"inputs", bad}}, "cfg.json");
      ADD_FAILURE() << "inputs = '" << bad << "' was taken";
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()), "inputs = " + bad + ": expected camera+route, route, camera or none");
    }
  }
  o.inputs = Inputs::kNone;
  o.kinematics = Kinematics::kNone;
  const std::string both = o.check();
  EXPECT_NE(both.find("inputs = none"), std::string::npos) << both;
  EXPECT_NE(both.find("kinematics = none"), std::string::npos) << both;
  try {
    apply_json(o, nlohmann::json::parse(R"({"kinematics": "jerk"})"), "cfg.json");
    FAIL() << "kinematics = jerk was taken";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("kinematics = jerk: expected none, speed, speed+accel or history"),
              std::string::npos)
        << e.what();
  }
  o.kinematics = Kinematics::kSpeed;
  o.inputs = Inputs::kNone;
  for (const std::string m : {"dal", "mixstyle", "diva"}) {
    o.method = m;
    EXPECT_NE(o.check().find("inputs = none: method " + m + " needs the image"), std::string::npos) << o.check();
  }
  for (const std::string m : {"ours", "e2e-nt", "traj-irm", "rip", "latent-irmv1"}) {
    o.method = m;
    EXPECT_EQ(o.check(), "") << m;
  }
}

// inputs camera: the route-map sets are never looked at. A dataset with two sets and no choice
// (an error for camera+route) and an unreadable index trains; the input is the camera's three
// channels, the same as the first three of the full input.
TEST(TrainInputs, CameraOnlyOpensNoRouteMap) {
  const auto dir = test::tiny_train_dataset("inputs-cam", 40, true);
  TrainOptions full = test::tiny_options("e2e-nt");
  const sample::DataSource src6(read_unchecked(dir), train::detail::source_options_of(full));
  const sample::Batch b6 = sample::make_batch(src6, {0, 5});
  ASSERT_EQ(b6.channels, 6);
  fs::create_directories(dir / "routemaps/other");
  std::ofstream(dir / "routemaps/other/index.csv") << "not,a\nroute-map index\n";
  std::ofstream(dir / "routemaps/osm/index.csv") << "garbage\n";
  EXPECT_ANY_THROW({ const sample::DataSource several(read_unchecked(dir), train::detail::source_options_of(full)); });

  TrainOptions o = full;
  o.inputs = Inputs::kCamera;
  const sample::DataSource src3(read_unchecked(dir), train::detail::source_options_of(o));
  EXPECT_EQ(src3.routemap_set(), "");
  EXPECT_TRUE(src3.warnings().empty()) << src3.warnings()[0];
  const sample::Batch b3 = sample::make_batch(src3, {0, 5});
  ASSERT_EQ(b3.channels, 3);
  const std::size_t plane = std::size_t(b3.width) * b3.height;
  ASSERT_EQ(b3.images.size(), 2 * 3 * plane);
  for (int j = 0; j < 2; ++j)
    EXPECT_TRUE(std::equal(b3.images.begin() + j * 3 * plane, b3.images.begin() + (j + 1) * 3 * plane,
                           b6.images.begin() + j * 6 * plane))
        << "sample " << j;

  o.steps = 3;
  RunOptions r;
  r.datasets = {dir};
  r.run_dir = test::temp_dir("inputs-cam-run");
  const auto res = run_training(o, r);
  PredictOptions po;
  po.model = res.model;
  po.dataset = dir;
  EXPECT_EQ(predict(po).size(), 80u);
}

// inputs route: the camera images are not read (deleted here); their channels are zero.
TEST(TrainInputs, RouteOnlyReadsNoCameraImage) {
  const auto dir = test::tiny_train_dataset("inputs-route", 40, true);
  fs::remove_all(dir / "images");
  TrainOptions o = test::tiny_options("e2e-nt");
  o.inputs = Inputs::kRoute;
  const sample::DataSource src(read_unchecked(dir), train::detail::source_options_of(o));
  const sample::Batch b = sample::make_batch(src, {3});
  ASSERT_EQ(b.channels, 6);
  const std::size_t plane = std::size_t(b.width) * b.height;
  EXPECT_TRUE(std::all_of(b.images.begin(), b.images.begin() + 3 * plane, [](float x) { return x == 0.0f; }));
  EXPECT_TRUE(std::any_of(b.images.begin() + 3 * plane, b.images.end(), [](float x) { return x > 0.0f; }));
}

// kinematics none: the encoder's output does not depend on the speed (the decoder still does).
TEST(TrainInputs, KinematicsNoneKeepsTheSpeedOutOfTheEncoder) {
  TrainOptions o = test::tiny_options("e2e-nt");
  o.kinematics = Kinematics::kNone;
  train::detail::Net net(o, 2);
  net->eval();
  const auto dir = test::tiny_train_dataset("inputs-kin-none", 40);
  const sample::DataSource src(read_unchecked(dir), train::detail::source_options_of(o));
  sample::Batch b = sample::make_batch(src, {7, 7});
  b.speed[1] = 11.0f;
  const auto t = train::detail::to_tensors(b, src.times(), torch::Device(torch::kCPU), o);
  EXPECT_FALSE(t.kin.defined());
  torch::NoGradGuard ng;
  const auto z = net->latent(0, t.img, t.kin);
  EXPECT_LT((z[0] - z[1]).abs().max().item<double>(), 1e-6);
  const auto p = train::detail::predict_batch(net, o, t);
  EXPECT_GT((p[0] - p[1]).abs().max().item<double>(), 1e-2) << "the decoder lost its speed input";
}

// inputs none: a dataset whose image files and route maps were all deleted trains and predicts;
// the model, which sees the speed alone (5 m/s straight against 3 m/s on a 20 m circle), learns:
// its loss falls and its ADE beats x = v·t, which cannot follow the circle.
TEST(TrainInputs, KinematicsOnlyLearnsWithoutAnyImageFile) {
  const auto dir = test::tiny_train_dataset("inputs-none", 60, true);
  fs::remove_all(dir / "images");
  fs::remove_all(dir / "routemaps");
  TrainOptions o = test::tiny_options("e2e-nt");
  o.inputs = Inputs::kNone;
  o.steps = 300;
  o.batch = 16;
  o.lr = 3e-3;
  o.checkpoint_every = 1000;
  RunOptions r;
  r.datasets = {dir};
  r.run_dir = test::temp_dir("inputs-none-run");
  const auto res = run_training(o, r);
  const auto risk = column(r.run_dir, "risk", "train");
  ASSERT_EQ(risk.size(), 300u);
  EXPECT_LT(mean_of(risk, 280, 300), 0.05 * mean_of(risk, 0, 20));
  PredictOptions po;
  po.model = res.model;
  po.dataset = dir;
  const auto preds = predict(po);
  ASSERT_EQ(preds.size(), 120u);
  const auto [ade, cv] = ade_and_cv(preds, *read_unchecked(dir), o);
  EXPECT_LT(ade, 0.3 * cv) << "model " << ade << " m, x = v t " << cv << " m";
}
