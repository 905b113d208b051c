// Learning checks of dgtrain (behaviour, not timing): what the trainer reports is what its
// predictions score, the model conditions on the speed, and the stages of `ours` do their job.
// White-box where a check needs the model itself (train/src/net.hpp).
#include <gtest/gtest.h>

#include <numeric>

#include <fstream>
#include <nlohmann/json.hpp>

#include "checkpoint.hpp"
#include "dgkit/core/future.hpp"
#include "dgkit/train/train.hpp"
#include "net.hpp"
#include "test_train_fixture.hpp"

using namespace dgkit;
using namespace dgkit::train;
namespace fs = std::filesystem;

namespace {

RunResult train_run(const TrainOptions& o, const fs::path& ds, const fs::path& run) {
  RunOptions r;
  r.datasets = {ds};
  r.run_dir = run;
  return run_training(o, r);
}

std::vector<nlohmann::json> metrics(const fs::path& run) {
  std::vector<nlohmann::json> out;
  std::ifstream in(run / "metrics.jsonl");
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
  return out;
}

train::detail::Net load(const fs::path& model) {
  auto a = train::detail::open_archive(model);
  const auto meta = train::detail::read_meta(a, model);
  train::detail::Net net(train::detail::options_of(meta, model), meta.n_envs);
  torch::serialize::InputArchive na;
  a.read("net", na);
  net->load(na);
  net->eval();
  return net;
}

// Straight drives at several speeds with the same images: only the speed tells them apart.
fs::path speeds_dataset(const std::string& tag) {
  std::vector<Sequence> seqs;
  for (double v : {2.0, 4.0, 6.0, 8.0})
    seqs.push_back(test::make_sequence("v" + std::to_string(int(v)), "sunny", 40, 0.1, test::straight(v, 0.0)));
  return test::train_dataset_of(tag, seqs);
}

}  // namespace

// The risk the trainer reports for the finished model in eval mode is the risk of the
// trajectories predict() writes for the same frames, recomputed here in double precision from
// core's ground-truth future (the definition dgeval scores).
TEST(TrainLearning, ReportedEvalRiskIsTheRiskOfThePredictions) {
  const auto ds = test::tiny_train_dataset("learn-risk", 40);
  auto o = test::tiny_options("e2e-nt");
  o.steps = 20;
  const auto res = train_run(o, ds, test::temp_dir("learn-risk-run"));
  PredictOptions po;
  po.model = res.model;
  po.dataset = ds;
  po.threads = 1;
  const auto preds = predict(po);
  const Dataset d = read_dataset(ds);
  const auto times = query_times({o.future_points, o.horizon_s, o.max_gap_s});
  double sum = 0, ade = 0;
  std::size_t points = 0, frames = 0;
  for (const auto& p : preds) {
    const auto& seq = *std::find_if(d.sequences.begin(), d.sequences.end(),
                                    [&](const Sequence& s) { return s.info.name == p.sequence; });
    const auto fut = future_of(seq, std::size_t(p.index), times, o.max_gap_s);
    if (!std::all_of(fut.begin(), fut.end(), [](const FuturePoint& f) { return f.valid; })) continue;  // not trained on
    double e = 0;
    for (std::size_t k = 0; k < fut.size(); ++k) {
      const auto ll = split_along_heading(p.x[k] - fut[k].x, p.y[k] - fut[k].y, fut[k].yaw);
      sum += (ll.lon * ll.lon + o.alpha * ll.lat * ll.lat) / (o.dist_scale_m * o.dist_scale_m);
      e += std::hypot(p.x[k] - fut[k].x, p.y[k] - fut[k].y);
      ++points;
    }
    ade += e / double(fut.size());
    ++frames;
  }
  ASSERT_EQ(frames, 20u);
  EXPECT_NEAR(res.eval_risk, sum / double(points), 1e-4 * sum / double(points));
  EXPECT_NEAR(res.eval_ade_m, ade / double(frames), 1e-4);
  const auto last = metrics(res.model.parent_path()).back();
  EXPECT_EQ(last["stage"], "eval");
  EXPECT_DOUBLE_EQ(last.at("risk").template get<double>(), res.eval_risk);
}

// Trained on straight drives whose images do not depend on the speed, the model can only
// separate them by v: the same input with v doubled moves x(3 s) out by more than half.
TEST(TrainLearning, PredictionsFollowTheConditioningSpeed) {
  const auto ds = speeds_dataset("learn-speed");
  auto o = test::tiny_options("e2e-nt");
  o.steps = 400;
  o.batch = 16;
  o.lr = 2e-3;
  const auto res = train_run(o, ds, test::temp_dir("learn-speed-run"));
  auto net = load(res.model);
  ReadOptions ro;
  auto d = std::make_shared<Dataset>(read_dataset(ds, ro));
  SourceOptions so;
  so.width = o.image_width;
  so.height = o.image_height;
  DataSource src(d, so);
  Batch b = make_batch(src, {0, 0});
  auto t = train::detail::to_tensors(b, src.times(), torch::Device(torch::kCPU), o);
  t.v = torch::tensor({3.0f, 6.0f});
  t.kin = t.v;
  const auto pred = train::detail::predict_batch(net, o, t);
  const double x3 = pred[0][15][0].item<double>(), x6 = pred[1][15][0].item<double>();
  EXPECT_GT(x3, 4.5);  // about 9 m
  EXPECT_GT(x6 - x3, 0.5 * x3) << "x(3 s) at 3 m/s " << x3 << ", at 6 m/s " << x6;
}

// ours: the inferred latents make the frozen GAN decoder reproduce the training futures
// (stage 2's gate, ADE under 0.5 m, with the recipe's early stop), and stage 3 trains with the
// recipe's penalty switched on: λ at the cpu preset's value once warmed up, a non-zero penalty,
// and a risk that falls. (Until λ was picked by leave-one-environment-out the gate was a
// weighted penalty below the risk; at λ = 1 m² it is not, by design.)
TEST(TrainLearning, OursStagesPassTheirGates) {
  std::vector<Sequence> seqs;
  int i = 0;
  for (double v : {3.0, 5.0, 7.0}) {
    seqs.push_back(
        test::make_sequence("s" + std::to_string(i), i % 2 ? "rain" : "sunny", 40, 0.1, test::straight(v, 0.0)));
    seqs.push_back(
        test::make_sequence("c" + std::to_string(i), i % 2 ? "sunny" : "rain", 40, 0.1, test::circle(v, 25.0)));
    ++i;
  }
  const auto ds = test::train_dataset_of("learn-ours", seqs);
  auto o = test::tiny_options("ours");
  const TrainOptions cpu = preset("cpu");  // the recipe's stage 2 and 3 weights
  o.lambda_start = cpu.lambda_start;
  o.lambda = cpu.lambda;
  o.latent_lambda = cpu.latent_lambda;
  o.latent_lambda2 = cpu.latent_lambda2;
  o.batch = 12;
  o.gan_steps = 600;
  o.n_critic = 1;
  o.latent_steps = 300;
  o.latent_tol = cpu.latent_tol;
  o.latent_batch = 64;
  o.decoder_width = 128;
  o.latent_dim = 16;
  o.pretrain_steps = 100;
  o.steps = 100;
  o.lambda_warmup = 50;
  const auto run = test::temp_dir("learn-ours-run");
  train_run(o, ds, run);
  double latent_ade = -1, iterations = -1, risk = -1, penalty = -1, lambda = -1;
  std::vector<double> risks;
  for (const auto& j : metrics(run)) {
    if (j["stage"] == "latents") latent_ade = j["latent_ade_m"], iterations = j["iterations"];
    if (j["stage"] == "finetune" && j.contains("loss")) {
      risk = j["risk"], penalty = j["penalty"], lambda = j["lambda"];
      risks.push_back(risk);
    }
  }
  EXPECT_GE(latent_ade, 0.0);
  EXPECT_LT(latent_ade, 0.5);
  EXPECT_GE(iterations, 1.0);
  EXPECT_LE(iterations, double(o.latent_steps));
  EXPECT_GT(risk, 0.0);
  EXPECT_GT(penalty, 0.0);
  EXPECT_DOUBLE_EQ(lambda, internal_weights(cpu).lambda);
  ASSERT_GE(risks.size(), 20u);
  const auto mean_of = [](auto first, auto last) { return std::accumulate(first, last, 0.0) / double(last - first); };
  EXPECT_LT(mean_of(risks.end() - 10, risks.end()), mean_of(risks.begin(), risks.begin() + 10));
}

// latent_init "zero": every sample's inference starts at the origin, so a latent depends on its
// future and speed alone and is a function the encoder can regress (latent-irmv1). On a straight
// drive at constant speed every future is the same, so every latent is; started from N(0, I)
// (the authors') they differ by the random start. One sample per chunk, no penalty coupling.
TEST(TrainLearning, ZeroStartedLatentsDependOnTheFutureAlone) {
  const auto ds = test::train_dataset_of("learn-latent-init",
                                         {test::make_sequence("s", "sunny", 45, 0.1, test::straight(5.0, 0.0)),
                                          test::make_sequence("r", "rain", 45, 0.1, test::straight(5.0, 0.0))});
  const auto spread = [&](const std::string& init) {
    auto o = test::tiny_options("ours");
    o.gan_steps = 20;
    o.latent_steps = 30;
    o.latent_batch = 1;
    EXPECT_TRUE(kLatentInitNames.parse(init, o.latent_init)) << init;
    o.pretrain_steps = o.steps = 1;
    const auto run = test::temp_dir("learn-latent-init-" + init);
    train_run(o, ds, run);
    torch::Tensor z;
    for (const auto& e : fs::directory_iterator(run / "cache")) {
      torch::serialize::InputArchive a;
      a.load_from(e.path().string());
      a.read("z", z);
    }
    EXPECT_GT(z.size(0), 10);
    return (z - z.slice(0, 0, 1)).abs().max().item<double>();
  };
  EXPECT_LT(spread("zero"), 1e-4);
  EXPECT_GT(spread("normal"), 0.1);
}

namespace {

// Every parameter of two checkpoints' networks is bit-identical.
bool same_weights(const fs::path& a, const fs::path& b) {
  auto na = load(a), nb = load(b);
  const auto pa = na->named_parameters(), pb = nb->named_parameters();
  if (pa.size() != pb.size()) return false;
  for (const auto& p : pa)
    if (!torch::equal(p.value(), pb[p.key()])) return false;
  return true;
}

}  // namespace

// The stages that regress the cached latents (ours' pretrain, latent-irmv1's train) see the
// samples as they are: a latent is that of the sample's own future, and a mirrored sample would
// be asked for its mirror image's latent. So `mirror` leaves them bit-identical, while the
// fine-tuning stage, whose targets are the (mirrored) futures, does change with it.
TEST(TrainLearning, LatentRegressionStagesAreNeverMirrored) {
  const auto ds =
      test::train_dataset_of("learn-mirror", {test::make_sequence("l", "sunny", 40, 0.1, test::circle(4.0, 15.0)),
                                              test::make_sequence("r", "rain", 40, 0.1, test::circle(4.0, -15.0))});
  const auto trained = [&](const std::string& method, double mirror) {
    auto o = test::tiny_options(method);
    o.kinematics = Kinematics::kHistory;
    o.mirror = mirror;
    o.pretrain_steps = 6;
    o.steps = 6;
    const auto run = test::temp_dir("learn-mirror-" + method + std::to_string(int(mirror)));
    train_run(o, ds, run);
    return run;
  };
  const auto o0 = trained("ours", 0.0), o1 = trained("ours", 1.0);
  EXPECT_TRUE(same_weights(o0 / "stages" / "2-pretrain.pt", o1 / "stages" / "2-pretrain.pt"));
  EXPECT_FALSE(same_weights(o0 / "model.pt", o1 / "model.pt"));  // fine-tuning mirrors
  EXPECT_TRUE(same_weights(trained("latent-irmv1", 0.0) / "model.pt", trained("latent-irmv1", 1.0) / "model.pt"));
}
