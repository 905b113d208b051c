// Models and losses: shapes, penalties, gradients against finite differences (double).
#include <gtest/gtest.h>

#include "dgkit/train/nn.hpp"
#include "dgkit/train/options.hpp"

using namespace dgkit::train;
using torch::Tensor;

namespace {

const auto kD = torch::TensorOptions().dtype(torch::kFloat64);

nn::EncoderConfig tiny_encoder(std::string norm = "batch") {
  nn::EncoderConfig c;
  c.in_height = 8;
  c.in_width = 16;
  c.channels = {3, 4};
  c.kernels = {3, 3};
  c.strides = {1, 1};
  c.fc = 8;
  c.out = 6;
  c.norm = std::move(norm);
  return c;
}

struct Toy {
  nn::Encoder enc{tiny_encoder()};
  nn::Decoder dec{6, 16, nn::Scales{}};
  Tensor img, v, t, y, head, mask;
  Toy() {
    torch::manual_seed(3);
    enc = nn::Encoder(tiny_encoder());
    dec = nn::Decoder(6, 16, nn::Scales{});
    enc->to(torch::kFloat64);
    dec->to(torch::kFloat64);
    img = torch::rand({3, 6, 8, 16}, kD);
    v = torch::tensor({2.0, 5.0, 9.0}, kD);
    t = torch::linspace(0.25, 3.0, 4, kD).unsqueeze(0).expand({3, 4});
    y = torch::randn({3, 4, 2}, kD) * 5;
    head = torch::randn({3, 4}, kD) * 0.2;
    mask = torch::ones({3, 4}, kD);
    mask[2][3] = 0;
  }
  Tensor risk() { return nn::risk(dec->forward(t, enc->forward(img, v), v), y, head, mask, 5.0, 25.0); }
};

// Element j of t in logical (row-major) order, as a view: works for any layout (the encoder's
// convolution weights are channels-last).
Tensor element(const Tensor& t, std::int64_t j) {
  Tensor e = t;
  std::vector<std::int64_t> idx(std::size_t(t.dim()));
  for (std::int64_t d = t.dim() - 1; d >= 0; --d) {
    idx[std::size_t(d)] = j % t.size(d);
    j /= t.size(d);
  }
  for (std::int64_t d = 0; d < t.dim(); ++d) e = e.select(0, idx[std::size_t(d)]);
  return e;
}

// Checks d f / d p (autograd) against central differences for a few elements of each tensor.
void expect_grad_matches_fd(const std::function<Tensor()>& f, const std::vector<Tensor>& params) {
  for (const auto& p : params) p.mutable_grad() = Tensor();
  const auto val = f();
  const auto grads = torch::autograd::grad({val}, params, {}, false, false, true);
  int checked = 0;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const auto p = params[i].detach();
    for (std::int64_t j = 0; j < p.numel(); j += std::max<std::int64_t>(1, p.numel() / 3)) {
      const double h = 1e-6;
      auto x = element(p, j);
      const double orig = x.item<double>();
      double fp, fm;
      {
        torch::NoGradGuard ng;
        x.fill_(orig + h);
      }
      fp = f().item<double>();
      {
        torch::NoGradGuard ng;
        x.fill_(orig - h);
      }
      fm = f().item<double>();
      {
        torch::NoGradGuard ng;
        x.fill_(orig);
      }
      const double fd = (fp - fm) / (2 * h);
      const double ad = grads[i].defined() ? element(grads[i], j).item<double>() : 0.0;
      EXPECT_NEAR(ad, fd, 1e-5 * std::max(1.0, std::abs(fd))) << "param " << i << " element " << j;
      ++checked;
    }
  }
  EXPECT_GT(checked, 4);
}

}  // namespace

TEST(TrainNn, Shapes) {
  nn::EncoderConfig c;
  nn::Encoder enc(c);
  nn::Decoder dec(64, 512, nn::Scales{});
  nn::Critic critic(16, 32);
  const auto z = enc->forward(torch::rand({2, 6, c.in_height, c.in_width}), torch::tensor({1.0f, 2.0f}));
  EXPECT_EQ(z.sizes(), (std::vector<std::int64_t>{2, 64}));
  const auto y = dec->forward(torch::rand({2, 16}), z, torch::tensor({1.0f, 2.0f}));
  EXPECT_EQ(y.sizes(), (std::vector<std::int64_t>{2, 16, 2}));
  EXPECT_EQ(critic->forward(torch::rand({5, 33})).sizes(), (std::vector<std::int64_t>{5, 1}));
  // The paper's decoder: 66 -> 512 -> 512 -> 512 -> 256 -> 2.
  EXPECT_EQ(dec->l1->weight.sizes(), (std::vector<std::int64_t>{512, 66}));
  EXPECT_EQ(dec->l4->weight.sizes(), (std::vector<std::int64_t>{256, 512}));
  EXPECT_EQ(dec->out->weight.sizes(), (std::vector<std::int64_t>{2, 256}));
}

TEST(TrainNn, RiskSplitsAlongTheTrueHeading) {
  // Error (1, 0) with the true heading at 90°: purely lateral -> alpha * 1².
  const auto pred = torch::tensor({1.0, 0.0}, kD).view({1, 1, 2});
  const auto truth = torch::zeros({1, 1, 2}, kD);
  const auto head = torch::full({1, 1}, M_PI / 2, kD);
  const auto mask = torch::ones({1, 1}, kD);
  EXPECT_NEAR(nn::risk(pred, truth, head, mask, 5.0, 1.0).item<double>(), 5.0, 1e-12);
  EXPECT_NEAR(nn::risk(pred, truth, head * 0, mask, 5.0, 1.0).item<double>(), 1.0, 1e-12);
  EXPECT_NEAR(nn::risk(pred * 25, truth, head * 0, mask, 5.0, 25.0).item<double>(), 1.0, 1e-12);
}

TEST(TrainNn, VelocityAndAccelerationMatchFiniteDifferences) {
  torch::manual_seed(1);
  nn::Decoder dec(8, 32, nn::Scales{});
  dec->to(torch::kFloat64);
  const auto z = torch::randn({2, 8}, kD);
  const auto v = torch::tensor({3.0, 7.0}, kD);
  const auto t = torch::tensor({{0.5, 1.0, 2.5}, {0.2, 1.7, 3.0}}, kD);
  const auto k = nn::kinematics(dec, t, z, v);
  const double h = 1e-3;
  torch::NoGradGuard ng;
  const auto p = [&](double dt) { return dec->forward(t + dt, z, v); };
  const auto vel_fd = (p(h) - p(-h)) / (2 * h);
  const auto acc_fd = (p(h) - 2 * p(0) + p(-h)) / (h * h);
  EXPECT_LT((k.vel - vel_fd).abs().max().item<double>(), 1e-6);
  const double acc_max = k.acc.abs().max().item<double>();
  EXPECT_GT(acc_max, 1e-5);  // not trivially zero
  EXPECT_LT((k.acc - acc_fd).abs().max().item<double>(), 1e-3 * acc_max);
}

TEST(TrainNn, NirmPenaltyIsNonZeroAndReachesTheEncoder) {
  Toy toy;
  const auto dparams = toy.dec->parameters();
  const auto pen = [&] { return nn::grad_norm_penalty(toy.risk(), dparams); };
  EXPECT_GT(pen().item<double>(), 1e-8);
  // Its gradient w.r.t. the encoder (double backward through the decoder) matches finite
  // differences: the penalty does not silently stop at the decoder.
  expect_grad_matches_fd(pen, toy.enc->parameters());
  const auto g = torch::autograd::grad({pen()}, toy.enc->parameters(), {}, false, false, true);
  double norm = 0;
  for (const auto& x : g) norm += x.defined() ? x.pow(2).sum().item<double>() : 0.0;
  EXPECT_GT(norm, 1e-12);
}

TEST(TrainNn, Irmv1PenaltyIsNonZeroAndReachesTheEncoder) {
  Toy toy;
  const auto pen = [&] {
    const auto out = toy.dec->forward(toy.t, toy.enc->forward(toy.img, toy.v), toy.v);
    return nn::irmv1_penalty([&](const Tensor& w) { return nn::risk(w * out, toy.y, toy.head, toy.mask, 5.0, 25.0); },
                             kD);
  };
  EXPECT_GT(pen().item<double>(), 1e-8);
  expect_grad_matches_fd(pen, toy.enc->parameters());
}

TEST(TrainNn, GradientPenaltyEqualsItsDefinition) {
  // Toy critic D(x) = 0.5 c ‖x‖²: ∇D(x̂) = c x̂, so GP = mean (c ‖x̂‖ − 1)².
  const double c = 0.7;
  const auto real = torch::randn({5, 3}, kD), fake = torch::randn({5, 3}, kD);
  const auto eps = torch::rand({5}, kD);
  const auto gp = nn::gradient_penalty([&](const Tensor& x) { return 0.5 * c * x.pow(2).sum(1); }, real, fake, eps);
  const auto xh = eps.view({-1, 1}) * real + (1 - eps.view({-1, 1})) * fake;
  const auto expected = (c * xh.norm(2, 1) - 1).pow(2).mean();
  EXPECT_NEAR(gp.item<double>(), expected.item<double>(), 1e-12);
  // Linear critic a·x: GP = (‖a‖ − 1)² whatever the inputs.
  const auto a = torch::tensor({3.0, 0.0, 4.0}, kD);
  const auto gp2 = nn::gradient_penalty([&](const Tensor& x) { return x.matmul(a); }, real, fake);
  EXPECT_NEAR(gp2.item<double>(), 16.0, 1e-12);
  // Differentiable w.r.t. the critic's parameters (double backward).
  auto s = torch::full({}, c, kD).requires_grad_(true);
  const auto gp3 = nn::gradient_penalty([&](const Tensor& x) { return 0.5 * s * x.pow(2).sum(1); }, real, fake, eps);
  const auto g = torch::autograd::grad({gp3}, {s})[0];
  const auto n = xh.norm(2, 1);
  EXPECT_NEAR(g.item<double>(), (2 * (c * n - 1) * n).mean().item<double>(), 1e-10);
}

TEST(TrainNn, GradientReversalFlipsTheGradient) {
  auto x = torch::tensor({1.0, 2.0}, kD).requires_grad_(true);
  const auto y = nn::gradient_reversal(x, 0.5).pow(2).sum();
  const auto g = torch::autograd::grad({y}, {x})[0];
  EXPECT_NEAR(g[0].item<double>(), -1.0, 1e-12);
  EXPECT_NEAR(g[1].item<double>(), -2.0, 1e-12);
}

TEST(TrainNn, MixStyleKeepsShapesAndMixesStatistics) {
  torch::manual_seed(0);
  const auto x = torch::randn({4, 3, 5, 5}) * torch::arange(1, 5).view({4, 1, 1, 1});
  const auto y = nn::mixstyle(x, 1.0, 0.1);
  EXPECT_EQ(y.sizes(), x.sizes());
  EXPECT_GT((y - x).abs().max().item<double>(), 1e-3);
  EXPECT_TRUE(nn::mixstyle(x, 0.0, 0.1).equal(x));
}

TEST(TrainNn, GaussianKlMatchesTheClosedFormWorkedByHand) {
  // q = N((1, -0.5), diag(0.5, 2)), p = N((0, 0.5), diag(1, 0.25)). Per dimension
  // KL = ½ (ln(σp²/σq²) + (σq² + (μq − μp)²)/σp² − 1):
  //   ½ (ln 2 + 1.5 − 1) = 0.5965736,  ½ (ln 0.125 + 12 − 1) = 4.4602792.
  const nn::DiagGaussian q{torch::tensor({{1.0, -0.5}}, kD), torch::log(torch::tensor({{0.5, 2.0}}, kD))};
  const nn::DiagGaussian p{torch::tensor({{0.0, 0.5}}, kD), torch::log(torch::tensor({{1.0, 0.25}}, kD))};
  EXPECT_NEAR(nn::gaussian_kl(q, p).item<double>(), 0.5965736 + 4.4602792, 1e-6);
  // Against N(0, I): ½ (0.5 + 1 − 1 − ln 0.5) + ½ (2 + 0.25 − 1 − ln 2) = 0.5965736 + 0.2784264.
  EXPECT_NEAR(nn::gaussian_kl(q, {}).item<double>(), 0.875, 1e-6);
  EXPECT_NEAR(nn::gaussian_kl(q, q).item<double>(), 0.0, 1e-12);
  // split() halves the last dimension; sample() is mean + σ·ε.
  const auto g = nn::DiagGaussian::split(torch::tensor({{1.0, 2.0, 0.0, 0.0}}, kD));
  EXPECT_TRUE(g.mean.equal(torch::tensor({{1.0, 2.0}}, kD)));
  torch::manual_seed(1);
  const auto s = nn::DiagGaussian{torch::zeros({20000, 1}, kD), torch::full({20000, 1}, std::log(4.0), kD)}.sample();
  EXPECT_NEAR(s.std().item<double>(), 2.0, 0.05);
}

TEST(TrainNn, ImageDecoderGivesTheRequestedSize) {
  nn::ImageDecoder d(10, 6, 4, 8, 5);
  const auto x = d->forward(torch::randn({3, 10}));
  EXPECT_EQ(x.sizes(), (std::vector<std::int64_t>{3, 6, 4, 8}));
  nn::ImageDecoder odd(10, 6, 12, 25, 5);
  EXPECT_EQ(odd->forward(torch::randn({2, 10})).sizes(), (std::vector<std::int64_t>{2, 6, 12, 25}));
}

// The paper preset's encoder is the authors' EncoderWithV: 691 520 parameters and a 1×1×64 map
// for a 6×200×400 input; with the NT decoder (691 458 parameters).
TEST(TrainNn, PaperEncoderIsTheAuthorsNetwork) {
  nn::EncoderConfig c;
  c.in_height = 200;
  c.in_width = 400;
  c.channels = {64, 128, 256, 64};
  c.kernels = {5, 5, 3, 3};
  c.strides = {3, 4, 2, 2};
  c.fc = 256;
  c.out = 64;
  nn::Encoder enc(c);
  std::int64_t n = 0;
  for (const auto& p : enc->parameters()) n += p.numel();
  EXPECT_EQ(n, 691520);
  EXPECT_EQ(enc->feature_dim(), 64);
  nn::Decoder dec(64, 512, nn::Scales{});
  n = 0;
  for (const auto& p : dec->parameters()) n += p.numel();
  EXPECT_EQ(n, 691458);
  EXPECT_EQ(enc->forward(torch::rand({2, 6, 200, 400}), torch::tensor({1.0f, 2.0f})).sizes(),
            (std::vector<std::int64_t>{2, 64}));
  // The head sees where things are: moving a bright blob changes the features (a global
  // average pool over a translation-equivariant trunk would barely notice).
  enc->eval();
  auto a = torch::zeros({1, 6, 200, 400}), b = torch::zeros({1, 6, 200, 400});
  a.index_put_({0, torch::indexing::Slice(), torch::indexing::Slice(80, 120), torch::indexing::Slice(40, 80)}, 1.0);
  b.index_put_({0, torch::indexing::Slice(), torch::indexing::Slice(80, 120), torch::indexing::Slice(320, 360)}, 1.0);
  EXPECT_GT((enc->features(a) - enc->features(b)).abs().max().item<double>(), 1e-3);
}

// The cpu preset's encoder normalises each sample by itself (group norm): a sample's output is the
// same in training mode, inside a batch, as in eval mode alone. A frozen decoder turns any shift
// of the encoder's output into a different trajectory (docs/experiment.md, 2026-12-22 evening);
// with batch norm the two modes differ.
TEST(TrainNn, CpuPresetEncoderIsTheSameInTrainingAndEvalMode) {
  const auto gap = [](const std::string& norm) {
    TrainOptions o = preset("cpu");
    o.method = "ours";
    EXPECT_TRUE(kNormNames.parse(norm, o.norm)) << norm;
    torch::manual_seed(3);
    nn::Encoder enc(nn::encoder_config(o));
    const auto c = enc->cfg;
    const auto img = torch::rand({4, c.in_channels, c.in_height, c.in_width});
    const auto kin = torch::rand({4, c.kinematic_inputs});
    enc->train();
    const auto in_batch = enc->forward(img, kin).narrow(0, 0, 1);
    enc->eval();
    const auto alone = enc->forward(img.narrow(0, 0, 1), kin.narrow(0, 0, 1));
    return (in_batch - alone).abs().max().item<double>();
  };
  EXPECT_EQ(preset("cpu").norm, Norm::kGroup);
  EXPECT_LT(gap("group"), 1e-5);
  EXPECT_GT(gap("batch"), 1e-3);
}

// The channels-last trunk (batch norm or none) is a layout, not a different network: from one
// seed the same weights, the same output and the same gradients as the contiguous one.
TEST(TrainNn, ChannelsLastTrunkIsTheSameNetwork) {
  const auto run = [](bool channels_last) {
    auto c = tiny_encoder("batch");
    c.channels_last = channels_last;
    torch::manual_seed(5);
    nn::Encoder enc(c);
    torch::manual_seed(6);
    const auto img = torch::rand({3, 6, c.in_height, c.in_width});
    const auto out = enc->forward(img, torch::tensor({1.0f, 4.0f, 9.0f}));
    out.pow(2).sum().backward();
    return std::make_pair(out.detach(), enc->convs[0]->weight.grad().contiguous());
  };
  const auto [a, ga] = run(false);
  const auto [b, gb] = run(true);
  EXPECT_LT((a - b).abs().max().item<double>(), 1e-5);
  EXPECT_LT((ga - gb).abs().max().item<double>(), 1e-4 * (1.0 + ga.abs().max().item<double>()));
  TrainOptions o = preset("paper");
  EXPECT_TRUE(nn::encoder_config(o).channels_last);
  o.norm = Norm::kGroup;
  EXPECT_FALSE(nn::encoder_config(o).channels_last);
}

// Every Linear and Conv2d: Kaiming uniform (a = 0, fan in: bound √(6 / fan_in)), bias 0.01.
TEST(TrainNn, InitialisationIsTheAuthors) {
  torch::manual_seed(5);
  nn::Decoder dec(64, 512, nn::Scales{});
  const auto& w = dec->l2->weight;
  const double bound = std::sqrt(6.0 / 512.0);
  EXPECT_LE(w.abs().max().item<double>(), bound + 1e-9);
  EXPECT_NEAR(w.std().item<double>(), bound / std::sqrt(3.0), 0.02 * bound);
  EXPECT_TRUE(dec->l2->bias.eq(0.01f).all().item<bool>());
  nn::Encoder enc(tiny_encoder());
  EXPECT_TRUE(enc->convs[0]->bias.eq(0.01f).all().item<bool>());
  EXPECT_TRUE(enc->fc2->bias.eq(0.01f).all().item<bool>());
}

// At initialisation the decoder's output moves with t (LibTorch's default init left it about
// constant: 1 mm over 3 s); trained alone it fits x = v·t, y = 0 for v in [0, 15] m/s.
TEST(TrainNn, DecoderVariesWithTimeAndFitsConstantVelocity) {
  torch::manual_seed(11);
  nn::Decoder dec(16, 128, nn::Scales{});
  const auto t = torch::linspace(3.0 / 16, 3.0, 16).unsqueeze(0);
  {
    torch::NoGradGuard ng;
    const auto x = dec->forward(t, torch::randn({1, 16}), torch::full({1}, 5.0f)).select(2, 0);
    EXPECT_GT((x.max() - x.min()).item<double>(), 0.1);
  }
  torch::optim::Adam opt(dec->parameters(), torch::optim::AdamOptions(1e-3));
  const auto grid = torch::linspace(0.0, 15.0, 31);
  const auto tg = t.expand({31, 16});
  const auto target = torch::stack({grid.unsqueeze(1) * tg, torch::zeros_like(tg)}, 2);
  const auto z = torch::zeros({31, 16});
  for (int it = 0; it < 2000; ++it) {
    if (it == 1400)  // a tenth of the rate for the last steps
      for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(1e-4);
    const auto v = torch::rand({64}) * 15.0;
    const auto tt = t.expand({64, 16});
    const auto y = torch::stack({v.unsqueeze(1) * tt, torch::zeros_like(tt)}, 2);
    const auto loss = (dec->forward(tt, torch::zeros({64, 16}), v) - y).pow(2).mean();
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  torch::NoGradGuard ng;
  const auto err = (dec->forward(tg, z, grid) - target).norm(2, 2);  // [31 speeds, 16 times]
  EXPECT_LT(err.mean().item<double>(), 0.3) << "mean point error over v in [0, 15] m/s";
  EXPECT_LT(err.max().item<double>(), 0.6) << "largest point error";
}

TEST(TrainNn, StartStateIsTheDecoderAtZeroAndItsDerivative) {
  torch::manual_seed(2);
  nn::Decoder dec(8, 32, nn::Scales{});
  dec->to(torch::kFloat64);
  const auto z = torch::randn({3, 8}, kD);
  const auto v = torch::tensor({0.0, 4.0, 12.0}, kD);
  const auto s = nn::start_state(dec, z, v);
  torch::NoGradGuard ng;
  const auto at = [&](double t) { return dec->forward(torch::full({3, 1}, t, kD), z, v).select(1, 0); };
  EXPECT_LT((s.pos - at(0.0)).abs().max().item<double>(), 1e-12);
  EXPECT_LT((s.vel - (at(1e-5) - at(-1e-5)) / 2e-5).abs().max().item<double>(), 1e-6);
}

TEST(TrainNn, RiskPerSampleAndTheAuthorsPenaltyNormalisation) {
  Toy toy;
  const auto pred = toy.dec->forward(toy.t, toy.enc->forward(toy.img, toy.v), toy.v);
  const auto per = nn::risk_per_sample(pred, toy.y, toy.head, toy.mask, 5.0, 25.0);
  // Sample 2 has 3 valid points; the pooled risk weights samples by their point counts.
  const auto w = toy.mask.sum(1);
  EXPECT_NEAR(((per * w).sum() / w.sum()).item<double>(), toy.risk().item<double>(), 1e-12);
  const auto dparams = toy.dec->parameters();
  const auto r = toy.risk();
  const auto grads = torch::autograd::grad({r}, dparams, {}, true, false, true);
  double sum = 0, mean = 0;
  for (const auto& g : grads) sum += g.pow(2).sum().item<double>(), mean += g.pow(2).mean().item<double>();
  EXPECT_NEAR(nn::grad_norm_penalty(r, dparams, false).item<double>(), sum, 1e-12 * std::max(1.0, sum));
  EXPECT_NEAR(nn::grad_norm_penalty(r, dparams, true).item<double>(), mean, 1e-12 * std::max(1.0, mean));
}
