// dgtrain end to end on a tiny dataset: options, loader, every method, frozen decoder,
// latent cache, resume, prediction. Uses only the torch-free interface.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/train/loader.hpp"
#include "dgkit/train/train.hpp"
#include "test_train_fixture.hpp"

using namespace dgkit;
using namespace dgkit::train;
namespace fs = std::filesystem;

namespace {

std::vector<double> losses(const fs::path& run) {
  std::vector<double> out;
  std::ifstream in(run / "metrics.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("loss")) out.push_back(j["loss"].get<double>());  // step lines
  }
  return out;
}

RunResult train_tiny(const TrainOptions& o, const fs::path& ds, const fs::path& run, bool resume = false,
                     std::int64_t stop = -1, std::vector<std::string>* info = nullptr) {
  RunOptions r;
  r.datasets = {ds};
  r.run_dir = run;
  r.resume = resume;
  r.stop_after = stop;
  if (info) r.info = [info](const std::string& s) { info->push_back(s); };
  return run_training(o, r);
}

const fs::path& shared_ds() {
  static const fs::path p = test::tiny_train_dataset("train-run", 40);
  return p;
}

}  // namespace

TEST(TrainOptions, PresetsJsonAndChecks) {
  const auto p = preset("paper");
  EXPECT_EQ(p.batch, 32);
  EXPECT_EQ(p.image_width, 400);
  EXPECT_EQ(p.image_height, 200);
  EXPECT_EQ(p.decoder_width, 512);
  EXPECT_DOUBLE_EQ(p.lr, 3e-4);
  TrainOptions o;
  apply_json(o, nlohmann::json::parse(to_json_text(p)), "x");
  EXPECT_EQ(to_json(o), to_json(p));
  EXPECT_THROW(apply_json(o, nlohmann::json::parse(R"({"stepz": 3})"), "cfg.json"), UsageError);
  try {
    apply_json(o, nlohmann::json::parse(R"({"batch": "many"})"), "cfg.json");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("option 'batch': wrong type"), std::string::npos);
  }
  o = TrainOptions{};
  EXPECT_THROW(apply_json(o, nlohmann::json::parse(R"({"norm": "layer"})"), "cfg.json"), UsageError);
  o = TrainOptions{};
  try {
    apply_json(o, nlohmann::json::parse(R"({"latent_init": "uniform"})"), "cfg.json");
    FAIL() << "latent_init = uniform was taken";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("latent_init = uniform: expected normal or zero"), std::string::npos)
        << e.what();
  }
  // Written back by their names, read back to the same values.
  o.lr_schedule = LrSchedule::kCosine;
  o.gan_optimizer = GanOptimizer::kRmsprop;
  EXPECT_EQ(to_json(o).at("lr_schedule"), "cosine");
  TrainOptions back;
  apply_json(back, to_json(o), "dump");
  EXPECT_EQ(back.lr_schedule, LrSchedule::kCosine);
  EXPECT_EQ(back.gan_optimizer, GanOptimizer::kRmsprop);
  EXPECT_THROW(preset("huge"), UsageError);
  for (const auto& m : methods()) EXPECT_TRUE(is_method(m.name));
}

TEST(TrainLoader, BatchesArePerEnvironmentDeterministicAndUseCoreFutures) {
  ReadOptions ro;
  auto ds = std::make_shared<Dataset>(read_dataset(shared_ds(), ro));
  SourceOptions so;
  so.width = 32;
  so.height = 16;
  auto src = std::make_shared<DataSource>(ds, so);
  ASSERT_EQ(src->envs(), (std::vector<std::string>{"rain", "sunny"}));
  ASSERT_EQ(src->warnings().size(), 1u);  // no route maps
  EXPECT_NE(src->warnings()[0].find("camera image alone"), std::string::npos);
  // 40 frames at 10 Hz: frames 0..9 have a complete 3 s future.
  EXPECT_EQ(src->samples().size(), 2u * 10u);
  LoaderOptions lo;
  lo.batch = 6;
  lo.seed = 7;
  const auto a = batch_samples(*src, lo, 5), b = batch_samples(*src, lo, 5), c = batch_samples(*src, lo, 6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  ASSERT_EQ(a.size(), 6u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(src->samples()[a[i]].env, 0);
  for (int i = 3; i < 6; ++i) EXPECT_EQ(src->samples()[a[i]].env, 1);
  // Rank slices of a 2-process run make up the 1-process batch.
  LoaderOptions r0 = lo, r1 = lo;
  lo.batch = 8;
  r0.batch = r1.batch = 8;
  r0.world = r1.world = 2;
  r1.rank = 1;
  const auto all = batch_samples(*src, lo, 3), s0 = batch_samples(*src, r0, 3), s1 = batch_samples(*src, r1, 3);
  EXPECT_EQ((std::vector<std::size_t>{s0[0], s0[1], s1[0], s1[1], s0[2], s0[3], s1[2], s1[3]}), all);
  // Threaded loader yields the same batches in order.
  Loader loader(src, lo, 3);
  const Batch first = loader.next();
  EXPECT_EQ(first.index, 3);
  EXPECT_EQ(first.sample, std::vector<std::int64_t>(all.begin(), all.end()));
  EXPECT_EQ(loader.next().index, 4);
  // Futures are core's.
  const auto& ref = src->samples()[all[0]];
  const auto fut = future_of(ds->sequences[ref.seq], ref.frame, src->times(), 0.3);
  EXPECT_FLOAT_EQ(first.future[2 * 15], float(fut[15].x));
  EXPECT_FLOAT_EQ(first.future[2 * 15 + 1], float(fut[15].y));
  EXPECT_EQ(first.images.size(), 8u * 6u * 16u * 32u);
  // Route channels are zero without route maps.
  EXPECT_EQ(*std::max_element(first.images.begin() + 3 * 16 * 32, first.images.begin() + 6 * 16 * 32), 0.0f);
}

TEST(TrainLoader, ReadsRouteMapsWhenPresent) {
  const auto root = test::tiny_train_dataset("train-rm", 40, true);
  auto ds = std::make_shared<Dataset>(read_dataset(root));
  SourceOptions so;
  so.width = 32;
  so.height = 16;
  DataSource src(ds, so);
  EXPECT_TRUE(src.warnings().empty());
  EXPECT_EQ(src.routemap_set(), "osm");
  std::vector<float> img(src.image_floats());
  src.load_image(0, img.data());
  // The fixture draws the route in OpenCV's BGR (255, 0, 0), i.e. blue: route channel 5.
  EXPECT_GT(*std::max_element(img.begin() + 5 * 16 * 32, img.begin() + 6 * 16 * 32), 0.9f);
  EXPECT_EQ(*std::max_element(img.begin() + 3 * 16 * 32, img.begin() + 4 * 16 * 32), 0.0f);
  so.routemaps = "nope";
  EXPECT_THROW(DataSource(ds, so), UsageError);
}

TEST(TrainRun, EveryMethodTrainsAndPredicts) {
  for (const auto& m : methods()) {
    SCOPED_TRACE(m.name);
    const auto run = test::temp_dir(std::string("train-") + m.name);
    const auto res = train_tiny(test::tiny_options(m.name), shared_ds(), run);
    ASSERT_TRUE(fs::exists(res.model));
    EXPECT_TRUE(std::isfinite(res.last_loss));
    EXPECT_FALSE(losses(run).empty());
    PredictOptions po;
    po.model = res.model;
    po.dataset = shared_ds();
    po.threads = 1;
    const auto preds = predict(po);
    ASSERT_EQ(preds.size(), 80u);  // every frame
    EXPECT_EQ(preds[0].t.size(), 16u);
    EXPECT_DOUBLE_EQ(preds[0].t.back(), 3.0);
    for (const auto& p : preds)
      for (double x : p.x) ASSERT_TRUE(std::isfinite(x));
    const auto meta = nlohmann::json::parse(checkpoint_meta(res.model));
    EXPECT_EQ(meta["method"], m.name);
    EXPECT_EQ(meta["dataset_manifest_sha256"].get<std::string>().size(), 64u);
    EXPECT_EQ(meta["options"]["method"], m.name);
  }
}

TEST(TrainRun, OursFreezesTheGanDecoderAndCachesLatents) {
  auto o = test::tiny_options("ours");
  o.steps = 4;
  o.lambda_warmup = 2;
  const auto run = test::temp_dir("train-ours");
  std::vector<std::string> info;
  const auto res = train_tiny(o, shared_ds(), run, false, -1, &info);
  const auto gan = run / "stages" / "0-gan.pt", pre = run / "stages" / "2-pretrain.pt";
  ASSERT_TRUE(fs::exists(gan) && fs::exists(pre) && fs::exists(run / "decoder.pt"));
  // Stage 3 starts from the GAN decoder and leaves it bit-identical.
  EXPECT_EQ(parameters_digest(gan, "dec0."), parameters_digest(res.model, "dec0."));
  EXPECT_EQ(parameters_digest(run / "decoder.pt", "dec0."), parameters_digest(res.model, "dec0."));
  // ... while the encoder is trained by pretrain and by finetune.
  EXPECT_NE(parameters_digest(gan, "enc0."), parameters_digest(pre, "enc0."));
  EXPECT_NE(parameters_digest(pre, "enc0."), parameters_digest(res.model, "enc0."));
  // Latents were inferred once and cached under the decoder's hash.
  std::size_t cached = 0;
  for (const auto& e : fs::directory_iterator(run / "cache"))
    cached += e.path().filename().string().rfind("latents-", 0) == 0;
  EXPECT_EQ(cached, 1u);
  // The NIRM penalty is active in finetune with its warm-up.
  std::ifstream in(run / "metrics.jsonl");
  std::string line;
  std::vector<double> lambdas, pens;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["stage"] == "finetune" && j.contains("loss")) {
      lambdas.push_back(j["lambda"]);
      pens.push_back(j["penalty"]);
    }
  }
  ASSERT_EQ(lambdas.size(), 4u);
  EXPECT_DOUBLE_EQ(lambdas[0], 0.5);
  EXPECT_DOUBLE_EQ(lambdas[3], 1.0);
  for (double p : pens) EXPECT_GT(p, 0.0);
  const auto cfg = nlohmann::json::parse(read_file(run / "config.json"));
  EXPECT_EQ(cfg["options"]["steps"], 4);
}

// Stage 2 runs every latent_steps iteration unless latent_tol is set; then each chunk stops at a
// window boundary once it gains less than that fraction, and the stage logs how many it ran.
TEST(TrainRun, LatentInferenceStopsEarlyOnlyWhenAskedTo) {
  const auto iterations = [](const TrainOptions& o, const std::string& name) {
    const auto run = test::temp_dir(name);
    train_tiny(o, shared_ds(), run);
    std::ifstream in(run / "metrics.jsonl");
    std::string line;
    while (std::getline(in, line))
      if (const auto j = nlohmann::json::parse(line); j["stage"] == "latents") return j["iterations"].get<double>();
    return -1.0;
  };
  auto o = test::tiny_options("ours");
  o.steps = 2;
  o.gan_steps = 2;
  o.pretrain_steps = 1;
  o.latent_steps = 4 * kLatentWindow;
  o.latent_batch = 1000;  // one chunk per environment: the mean is over whole chunks
  EXPECT_DOUBLE_EQ(iterations(o, "latents-all"), double(o.latent_steps));
  o.latent_tol = 0.9;  // stops at the first window that does not gain 90 %
  const double stopped = iterations(o, "latents-early");
  EXPECT_LT(stopped, double(o.latent_steps));
  EXPECT_GE(stopped, double(kLatentWindow));
}

// DIVA's published re-implementation trains only its regression term; here every part of the
// objective must move its own parameters: the three encoders, both learned priors (only the KL
// terms reach them), the domain classifier (only the CE), the image decoder (only the
// reconstruction) and the trajectory decoder (only the risk).
TEST(TrainRun, DivaTrainsEveryTermOfItsObjective) {
  auto o = test::tiny_options("diva");
  o.steps = 0;
  const auto before = train_tiny(o, shared_ds(), test::temp_dir("train-diva0"));
  o.steps = 3;
  o.diva_beta_warmup = 3;
  const auto run = test::temp_dir("train-diva");
  const auto after = train_tiny(o, shared_ds(), run);
  for (const char* part : {"enc0.", "qd.", "qx.", "pd.", "py.", "cd.", "px.", "dec0."}) {
    SCOPED_TRACE(part);
    EXPECT_NE(parameters_digest(before.model, part), parameters_digest(after.model, part));
  }
  std::ifstream in(run / "metrics.jsonl");
  std::string line;
  std::vector<double> betas;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (!j.contains("loss")) continue;  // the final evaluation line
    betas.push_back(j["lambda"]);
    EXPECT_GT(j["penalty"].get<double>(), 0.0);  // KL
    EXPECT_GT(j["domain_ce"].get<double>(), 0.0);
    EXPECT_GT(j["recon_nll"].get<double>(), 0.0);
    EXPECT_GT(j["risk"].get<double>(), 0.0);
  }
  ASSERT_EQ(betas.size(), 3u);
  EXPECT_NEAR(betas[0], 1.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(betas[2], 1.0);
}

// --poses: training and prediction read a pose set of the dataset instead of frames.csv.
TEST(TrainRun, PoseSetsFeedTrainingAndPrediction) {
  const auto ds = test::tiny_train_dataset("train-poses", 40);
  std::vector<Sequence> fast = read_dataset(ds).sequences;
  for (auto& s : fast)
    for (auto& f : s.frames) {
      f.v *= 2.0;
      f.speed *= 2.0;
    }
  add_pose_set(ds, "fast", "test", "{}", fast);
  auto o = test::tiny_options("e2e-nt");
  o.poses = "nope";
  EXPECT_THROW(train_tiny(o, ds, test::temp_dir("train-poses-bad")), DataError);
  o.poses = "fast";
  const auto run = test::temp_dir("train-poses");
  const auto res = train_tiny(o, ds, run);
  EXPECT_EQ(nlohmann::json::parse(read_file(run / "config.json"))["options"]["poses"], "fast");
  PredictOptions po;
  po.model = res.model;
  po.dataset = ds;
  po.threads = 1;
  const auto base = predict(po);
  po.poses = "fast";
  const auto twice = predict(po);
  ASSERT_EQ(base.size(), twice.size());
  double diff = 0;
  for (std::size_t i = 0; i < base.size(); ++i)
    for (std::size_t k = 0; k < base[i].x.size(); ++k) diff = std::max(diff, std::abs(base[i].x[k] - twice[i].x[k]));
  EXPECT_GT(diff, 1e-4);  // the speed input comes from the set
}

TEST(TrainRun, ResumeContinuesBitIdentically) {
  auto o = test::tiny_options("ours");
  o.steps = 4;
  o.gan_steps = 3;
  o.pretrain_steps = 3;
  const auto full = test::temp_dir("train-full"), part = test::temp_dir("train-part");
  const auto a = train_tiny(o, shared_ds(), full);
  // Killed in the middle of pretrain (gan 3 + latents 1 + 2 pretrain steps), then resumed.
  const auto b1 = train_tiny(o, shared_ds(), part, false, 6);
  EXPECT_TRUE(b1.stopped_early);
  EXPECT_FALSE(fs::exists(part / "model.pt"));
  std::vector<std::string> info;
  const auto b2 = train_tiny(o, shared_ds(), part, true, -1, &info);
  EXPECT_EQ(parameters_digest(a.model, ""), parameters_digest(b2.model, ""));
  EXPECT_EQ(losses(full), losses(part));
  bool from_cache = false;
  for (const auto& s : info) from_cache |= s.find("from cache") != std::string::npos;
  EXPECT_TRUE(from_cache);
  // Different options are refused on resume.
  o.lr = 1e-3;
  EXPECT_THROW(train_tiny(o, shared_ds(), part, true), UsageError);
}

TEST(TrainRun, CudaFailsClearlyWithoutAGpu) {
  auto o = test::tiny_options("e2e-nt");
  o.device = Device::kCuda;
  try {
    train_tiny(o, shared_ds(), test::temp_dir("train-cuda"));
    GTEST_SKIP() << "CUDA is available here";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("CUDA is not available"), std::string::npos);
  }
}

// Mirroring flips the camera image left-right, the route map about the ego's row (its lateral
// axis) and negates y and the heading of the future; twice is the identity.
TEST(TrainLoader, MirrorFlipsImagesAndTheLateralAxis) {
  Batch b;
  b.n = 1, b.k = 2, b.channels = 6, b.height = 2, b.width = 3;
  for (int i = 0; i < 36; ++i) b.images.push_back(float(i));
  b.future = {1.0f, 2.0f, 3.0f, -4.0f};
  b.heading = {0.1f, -0.2f};
  const Batch orig = b;
  mirror_sample(b, 0);
  EXPECT_EQ(b.future, (std::vector<float>{1.0f, -2.0f, 3.0f, 4.0f}));
  EXPECT_EQ(b.heading, (std::vector<float>{-0.1f, 0.2f}));
  EXPECT_EQ(std::vector<float>(b.images.begin(), b.images.begin() + 6),
            (std::vector<float>{2, 1, 0, 5, 4, 3}));  // camera R
  EXPECT_EQ(std::vector<float>(b.images.begin() + 18, b.images.begin() + 24),
            (std::vector<float>{21, 22, 23, 18, 19, 20}));  // route R: rows swapped
  mirror_sample(b, 0);
  EXPECT_EQ(b.images, orig.images);
  EXPECT_EQ(b.future, orig.future);
}

// Turn balancing repeats the left and right turns of an environment up to its straight count.
TEST(TrainLoader, TurnBalancingRepeatsTurnsUpToTheStraightCount) {
  std::vector<Sequence> seqs{test::make_sequence("s", "e", 60, 0.1, test::straight(5.0, 0.0)),
                             test::make_sequence("l", "e", 34, 0.1, test::circle(5.0, 15.0))};
  auto ds = std::make_shared<Dataset>(read_dataset(test::train_dataset_of("train-balance", seqs)));
  SourceOptions so;
  so.width = 32;
  so.height = 16;
  so.turn_balance = true;
  DataSource src(ds, so);
  ASSERT_EQ(src.turn_counts().at("straight"), 30u);  // frames 0..29 of the straight drive
  ASSERT_EQ(src.turn_counts().at("left"), 4u);       // frames 0..3 of the circle
  EXPECT_EQ(src.by_env()[0].size(), 34u);
  EXPECT_EQ(src.draw_pool(0).size(), 60u);  // 30 straight + the 4 left turns repeated to 30
  so.turn_balance = false;
  EXPECT_EQ(DataSource(ds, so).draw_pool(0).size(), 34u);
}
