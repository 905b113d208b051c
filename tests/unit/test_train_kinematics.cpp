// The kinematic options of dgtrain: the acceleration input (kinematics "speed+accel") and
// targets relative to constant acceleration (decoder_base "ca"). Checked against metrics'
// ca baseline, an independent implementation of the same rule in double precision.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/metrics/ade.hpp"
#include "dgkit/train/train.hpp"
#include "net.hpp"
#include "test_train_fixture.hpp"

using namespace dgkit;
using namespace dgkit::train;
namespace fs = std::filesystem;

namespace {

// A drive that accelerates and then brakes (speed 2 -> 8 -> 0 m/s), straight east.
test::State accel_then_brake(double t) {
  const double t1 = std::min(t, 4.0), t2 = std::max(0.0, std::min(t - 4.0, 4.0));
  const double x = 2.0 * t1 + 0.75 * t1 * t1 + 8.0 * t2 - 1.0 * t2 * t2;
  const double v = t < 4.0 ? 2.0 + 1.5 * t : std::max(0.0, 8.0 - 2.0 * (t - 4.0));
  return {x, 0.0, 0.0, v, 0.0};
}

const fs::path& kin_dataset() {
  static const fs::path p =
      test::train_dataset_of("kin", {test::make_sequence("a", "sunny", 100, 0.1, accel_then_brake),
                                     test::make_sequence("b", "rain", 100, 0.1, accel_then_brake)});
  return p;
}

}  // namespace

TEST(TrainKinematics, SamplesCarryCoresPastAcceleration) {
  const auto ds = std::make_shared<Dataset>(read_dataset(kin_dataset()));
  sample::SourceOptions so;
  so.width = 32;
  so.height = 16;
  const sample::DataSource src(ds, so);
  ASSERT_FALSE(src.samples().empty());
  const sample::Batch b = sample::make_batch(src, {0, 20, 45}, false);
  for (int j = 0; j < b.n; ++j) {
    const auto& ref = src.samples()[std::size_t(b.sample[j])];
    EXPECT_FLOAT_EQ(b.accel[j], float(past_acceleration(ds->sequences[ref.seq], ref.frame, 0.5, 0.3)));
  }
  EXPECT_NEAR(b.accel[1], 1.5, 1e-4);   // frame 20 (t = 2 s): accelerating
  EXPECT_NEAR(b.accel[2], -2.0, 1e-4);  // frame 45 (t = 4.5 s): braking
}

// With decoder_base "ca" the untrained model (its output layer starts at zero) predicts
// constant acceleration exactly: what predict() writes equals dgeval's ca baseline.
TEST(TrainKinematics, UntrainedCaModelIsTheConstantAccelerationBaseline) {
  TrainOptions o = test::tiny_options("e2e-nt");
  o.decoder_base = DecoderBase::kCa;
  o.kinematics = Kinematics::kSpeedAccel;
  o.steps = 0;
  const auto run = test::temp_dir("kin-ca");
  RunOptions r;
  r.datasets = {kin_dataset()};
  r.run_dir = run;
  run_training(o, r);
  PredictOptions po;
  po.model = run / "model.pt";
  po.dataset = kin_dataset();
  const auto pred = predict(po);
  const Dataset ds = read_dataset(kin_dataset());
  const metrics::Predictions ca = metrics::predict_baseline(ds, "ca", {});
  ASSERT_EQ(pred.size(), ca.samples.size());
  double worst = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    ASSERT_EQ(pred[i].sequence, ca.samples[i].sequence);
    ASSERT_EQ(pred[i].index, ca.samples[i].index);
    for (std::size_t k = 0; k < pred[i].t.size(); ++k) {
      worst = std::max(worst, std::abs(pred[i].x[k] - ca.samples[i].points[k].x));
      worst = std::max(worst, std::abs(pred[i].y[k] - ca.samples[i].points[k].y));
    }
  }
  EXPECT_LT(worst, 1e-3);  // float32 against double: metres
}

// kinematics "speed+accel": the encoder's head sees the acceleration (the same input with
// another acceleration gives another trajectory); "speed" ignores it.
TEST(TrainKinematics, AccelerationReachesTheEncoderOnlyWhenAsked) {
  for (const std::string kin : {"speed", "speed+accel"}) {
    TrainOptions o = test::tiny_options("e2e-nt");
    EXPECT_TRUE(kKinematicsNames.parse(kin, o.kinematics)) << kin;
    train::detail::Net net(o, 2);
    net->eval();
    const auto ds = std::make_shared<Dataset>(read_dataset(kin_dataset()));
    sample::SourceOptions so;
    so.width = o.image_width;
    so.height = o.image_height;
    const sample::DataSource src(ds, so);
    sample::Batch b = sample::make_batch(src, {20, 20});
    b.accel[1] = -3.0f;
    const auto t = train::detail::to_tensors(b, src.times(), torch::Device(torch::kCPU), o);
    const auto p = train::detail::predict_batch(net, o, t);
    const double diff = (p[0] - p[1]).abs().max().item<double>();
    // (identical rows of a batch may differ by float rounding, about 1e-5 m)
    if (kin == "speed")
      EXPECT_LT(diff, 1e-4);
    else
      EXPECT_GT(diff, 1e-2) << "the acceleration does not reach the encoder";
  }
  TrainOptions bad = test::tiny_options("e2e-nt");
  EXPECT_THROW(apply_json(bad, nlohmann::json::parse(R"({"kinematics": "jerk"})"), "cfg.json"), UsageError);
  // An option enum takes only its names: a config naming another is refused with them.
  try {
    apply_json(bad, nlohmann::json::parse(R"({"decoder_base": "cx"})"), "cfg.json");
    FAIL() << "decoder_base = cx was taken";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("decoder_base = cx: expected none, cv or ca"), std::string::npos) << e.what();
  }
}

// kinematics "history": each sample carries core's past_motion (speeds, then heading changes),
// mirroring flips the heading changes with the image, and the history reaches the encoder.
TEST(TrainKinematics, HistoryIsCoresPastMotionAndReachesTheEncoder) {
  TrainOptions o = test::tiny_options("e2e-nt");
  o.kinematics = Kinematics::kHistory;
  o.history_points = 4;
  o.history_s = 1.0;
  ASSERT_EQ(o.check(), "");
  const auto ds = std::make_shared<Dataset>(read_dataset(kin_dataset()));
  const sample::DataSource src(ds, train::detail::source_options_of(o));
  sample::Batch b = sample::make_batch(src, {20, 20, 45});
  ASSERT_EQ(b.history_points, 4);
  ASSERT_EQ(b.history.size(), 3u * 8u);
  for (int j = 0; j < b.n; ++j) {
    const auto& ref = src.samples()[std::size_t(b.sample[j])];
    float v[4], turn[4];
    past_motion(ds->sequences[ref.seq], ref.frame, 1.0, 4, o.max_gap_s, v, turn);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(b.history[std::size_t(j) * 8 + k], v[k]);
      EXPECT_EQ(b.history[std::size_t(j) * 8 + 4 + k], turn[k]);
    }
  }
  // Frame 45 (t = 4.5 s, braking at 2 m/s² since t = 4 s, when it reached 8 m/s):
  EXPECT_NEAR(b.history[2 * 8 + 0], 7.5f, 1e-4);   // 7.5 m/s at t = 4.25 s
  EXPECT_NEAR(b.history[2 * 8 + 3], 7.25f, 1e-4);  // 2 + 1.5 * 3.5 m/s at t = 3.5 s
  b.history[1 * 8 + 4 + 3] = 0.2f;                 // as if it had turned left 0.2 rad in the last second
  sample::Batch m = b;
  sample::mirror_sample(m, 1);
  EXPECT_EQ(m.history[1 * 8 + 4 + 3], -0.2f);
  EXPECT_EQ(m.history[1 * 8 + 0], b.history[1 * 8 + 0]);  // speeds unchanged
  train::detail::Net net(o, 2);
  net->eval();
  const auto t = train::detail::to_tensors(b, src.times(), torch::Device(torch::kCPU), o);
  ASSERT_EQ(t.kin.size(1), 9);
  const auto p = train::detail::predict_batch(net, o, t);
  EXPECT_GT((p[0] - p[1]).abs().max().item<double>(), 1e-2) << "the history does not reach the encoder";
  o.history_points = 0;
  EXPECT_NE(o.check().find("history_points"), std::string::npos);
}

// decoder_base "ca" starts G's output layer at zero, except for random-nt-nirm, whose decoder is
// never trained: zero there, it would output constant acceleration whatever the encoder says.
TEST(TrainKinematics, FrozenRandomDecoderIsNotZeroStarted) {
  for (const std::string method : {"e2e-nt", "random-nt-nirm"}) {
    TrainOptions o = test::tiny_options(method);
    o.decoder_base = DecoderBase::kCa;
    train::detail::Net net(o, 2);
    net->eval();
    const auto t = torch::linspace(0.1875, 3.0, 16).unsqueeze(0).expand({2, 16});
    const auto z = torch::randn({2, o.latent_dim});
    const auto v = torch::full({2}, 5.0);
    const double diff = (net->dec[0]->forward(t, z.slice(0, 0, 1).expand({2, -1}), v) - net->dec[0]->forward(t, z, v))
                            .abs()
                            .max()
                            .item<double>();
    if (method == "e2e-nt")
      EXPECT_EQ(diff, 0.0) << "e2e-nt starts at its base";
    else
      EXPECT_GT(diff, 1e-3) << "random-nt-nirm's frozen decoder ignores z";
  }
}
