// Loss scales (docs/dgtrain.md#loss-scales): λ, latent_lambda, latent_lambda2 and weight_decay
// are written on the authors' scale (the risk in metres²) and converted once, by
// internal_weights, to the risk dgkit computes on positions / dist_scale_m. Checked against the
// hand-derived factors, the presets' earlier internal values (bit for bit), old options files,
// and the authors' formula R + λ‖∇_w R‖² computed independently in metres.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/train/nn.hpp"
#include "dgkit/train/options.hpp"

using namespace dgkit;
using namespace dgkit::train;

// penalty weights × s², the ‖z‖² weight and weight decay / s², s = dist_scale_m.
TEST(TrainScales, InternalWeightsAreTheHandDerivedOnes) {
  TrainOptions o;
  o.lambda = 2.0;
  o.lambda_start = 0.5;
  o.latent_lambda = 0.3;
  o.latent_lambda2 = 0.02;
  o.weight_decay = 4e-3;
  for (const double s : {25.0, 10.0}) {
    o.dist_scale_m = s;
    const LossWeights w = internal_weights(o);
    EXPECT_DOUBLE_EQ(w.lambda, 2.0 * s * s);
    EXPECT_DOUBLE_EQ(w.lambda_start, 0.5 * s * s);
    EXPECT_DOUBLE_EQ(w.latent_lambda, 0.3 * s * s);
    EXPECT_DOUBLE_EQ(w.latent_lambda2, 0.02 / (s * s));
    EXPECT_DOUBLE_EQ(w.weight_decay, 4e-3 / (s * s));
  }
}

// The cpu and cpu-small presets train exactly as before the change: their internal values are
// the earlier ones bit for bit, but the cpu preset's λ, since picked by leave-one-environment-out
// (1 on the authors' scale = 625 internally). The paper preset states the authors' values as written.
TEST(TrainScales, PresetsKeepTheirEarlierInternalValues) {
  const LossWeights cpu = internal_weights(preset("cpu"));
  EXPECT_EQ(cpu.lambda, 625.0);
  EXPECT_EQ(cpu.lambda_start, 0.01);
  EXPECT_EQ(cpu.latent_lambda, 0.1);
  EXPECT_EQ(cpu.latent_lambda2, 1e-5);
  EXPECT_EQ(cpu.weight_decay, 1e-3);
  const LossWeights small = internal_weights(preset("cpu-small"));
  EXPECT_EQ(small.lambda, 1.0);
  EXPECT_EQ(small.lambda_start, 0.0);
  EXPECT_EQ(small.latent_lambda, 0.1);
  EXPECT_EQ(small.latent_lambda2, 1e-5);
  EXPECT_EQ(small.weight_decay, 0.0);
  const TrainOptions paper = preset("paper");
  EXPECT_EQ(paper.lambda_start, 0.1);
  EXPECT_EQ(paper.lambda, 10.0);
  EXPECT_EQ(paper.latent_lambda, 0.1);
  EXPECT_EQ(paper.latent_lambda2, 0.01);
  EXPECT_EQ(paper.weight_decay, 5e-4);
  const LossWeights pw = internal_weights(paper);
  EXPECT_EQ(pw.lambda, 10.0 * 625.0);
  EXPECT_EQ(pw.latent_lambda, 0.1 * 625.0);
  EXPECT_EQ(pw.latent_lambda2, 0.01 / 625.0);
  EXPECT_EQ(pw.weight_decay, 5e-4 / 625.0);
  for (const auto& p : presets()) EXPECT_EQ(preset(p.name).check(), "") << p.name;
}

// Options written before loss_scale existed (a run's config.json or checkpoint: every dump has
// method and preset) hold internal values; reading them converts to metres², so the run trains
// and resumes as it did. A partial --config is on the current scale; loss_scale is written.
TEST(TrainScales, OptionsWithoutLossScaleAreReadAsTheOldScale) {
  nlohmann::json old = to_json(preset("cpu"));
  ASSERT_EQ(old.at("loss_scale"), "metres");
  old.erase("loss_scale");
  // the cpu preset's weights as an earlier dgkit wrote them (on the risk / 25²; λ = 1 m² is 625)
  old["lambda"] = 625.0;
  old["lambda_start"] = 0.01;
  old["latent_lambda"] = 0.1;
  old["latent_lambda2"] = 1e-5;
  old["weight_decay"] = 1e-3;
  TrainOptions o;
  apply_json(o, old, "config.json");
  EXPECT_EQ(o.loss_scale, LossScale::kMetres);
  EXPECT_EQ(o.lambda, preset("cpu").lambda);
  EXPECT_EQ(o.weight_decay, 0.625);
  EXPECT_EQ(internal_weights(o).lambda, 625.0);
  EXPECT_EQ(internal_weights(o).weight_decay, 1e-3);
  EXPECT_EQ(to_json(o), to_json(preset("cpu")));

  TrainOptions partial;
  apply_json(partial, nlohmann::json{{"lambda", 0.5}}, "--config c.json");
  EXPECT_EQ(partial.lambda, 0.5);
  TrainOptions explicit_old;
  apply_json(explicit_old, nlohmann::json{{"lambda", 625.0}, {"loss_scale", "dist_scale"}}, "--config c.json");
  EXPECT_EQ(explicit_old.lambda, 1.0);
  EXPECT_EQ(explicit_old.loss_scale, LossScale::kMetres);
  TrainOptions bad;
  EXPECT_THROW(apply_json(bad, nlohmann::json{{"loss_scale", "furlongs"}}, "--config c.json"), UsageError);
}

namespace {

// The authors' risk in metres²: mean over points of e_lon² + α e_lat², e = pred - truth (m)
// split along the true heading; written out here without nn::risk.
torch::Tensor risk_m2(const torch::Tensor& pred, const torch::Tensor& truth, const torch::Tensor& heading,
                      double alpha) {
  const auto ex = pred.select(2, 0) - truth.select(2, 0), ey = pred.select(2, 1) - truth.select(2, 1);
  const auto lon = ex * torch::cos(heading) + ey * torch::sin(heading);
  const auto lat = -ex * torch::sin(heading) + ey * torch::cos(heading);
  return (lon.pow(2) + alpha * lat.pow(2)).mean();
}

}  // namespace

// The paper preset's NIRM objective as dgkit computes it (nn::risk on positions / 25 m, the
// penalty of nn::grad_norm_penalty, internal_weights) is the authors' R + λ‖∇_w R‖² in metres²
// with λ = 10, divided by 25²; with weight decay, so is every parameter's update direction
// ∇L + wd·w (what Adam and RMSprop see). Tiny decoder, double precision.
TEST(TrainScales, PaperNirmPenaltyIsTheAuthorsFormulaInMetres) {
  torch::manual_seed(3);
  const TrainOptions o = preset("paper");
  const LossWeights w = internal_weights(o);
  nn::Decoder g(4, 8, nn::Scales{o.time_scale_s, o.dist_scale_m, o.speed_scale_mps});
  g->to(torch::kDouble);
  const auto opts = torch::TensorOptions().dtype(torch::kDouble);
  const auto t = torch::linspace(0.1875, 3.0, 16, opts).unsqueeze(0).expand({3, 16});
  const auto z = torch::randn({3, 4}, opts), v = torch::tensor({2.0, 5.0, 9.0}, opts);
  const auto truth = torch::randn({3, 16, 2}, opts) * 10.0, heading = torch::randn({3, 16}, opts) * 0.2;
  const auto params = g->parameters();
  const auto pred = g->forward(t, z, v);

  const auto r = nn::risk(pred, truth, heading, torch::ones({3, 16}, opts), o.alpha, o.dist_scale_m);
  const auto loss = r + w.lambda * nn::grad_norm_penalty(r, params, o.penalty_norm == PenaltyNorm::kMean);

  const auto rm = risk_m2(pred, truth, heading, o.alpha);
  const auto gm = torch::autograd::grad({rm}, params, {}, true, true);
  torch::Tensor pm = torch::zeros({}, opts);
  for (const auto& gi : gm) pm = pm + gi.pow(2).mean();  // the authors' grad_penalty
  const auto authors = rm + o.lambda * pm;
  ASSERT_GT(pm.item<double>() * o.lambda, 1e-3 * rm.item<double>()) << "the penalty is negligible here";
  EXPECT_NEAR(loss.item<double>(), authors.item<double>() / 625.0, 1e-10 * authors.item<double>());

  const auto d_int = torch::autograd::grad({loss}, params, {}, true);
  const auto d_m = torch::autograd::grad({authors}, params, {}, true);
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto ours = d_int[i] + w.weight_decay * params[i];
    const auto theirs = (d_m[i] + o.weight_decay * params[i]) / 625.0;
    EXPECT_LT((ours - theirs).abs().max().item<double>(), 1e-10 * (theirs.abs().max().item<double>() + 1e-300)) << i;
  }
}
