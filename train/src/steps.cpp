// One step of each StepKind (docs/dgtrain.md#methods).
#include "trainer.hpp"

namespace dgkit::train::detail {

using torch::Tensor;

StepLog Trainer::step(const Stage& st, Tensors& t, const Optimizers& opts, std::int64_t step) {
  using Fn = StepLog (Trainer::*)(const Stage&, Tensors&, const Optimizers&, std::int64_t);
  Fn fn = nullptr;
  switch (st.info.kind) {
    case StepKind::kGan: fn = &Trainer::step_gan; break;
    case StepKind::kRegress: fn = &Trainer::step_regress; break;
    case StepKind::kPretrain: fn = &Trainer::step_pretrain; break;
    case StepKind::kTrajIrm: fn = &Trainer::step_traj_irm; break;
    case StepKind::kLatentIrm: fn = &Trainer::step_latent_irm; break;
    case StepKind::kDiva: fn = &Trainer::step_diva; break;
    case StepKind::kLatents: throw std::logic_error("latents: not a stepped stage");
  }
  return (this->*fn)(st, t, opts, step);
}

// Stage 1 (stage1_train_GAN.py): WGAN-GP on (points / dist_scale, v / speed_scale) with the
// real trajectories mirrored (y -> -y) with probability gan_mirror; the generator loss adds
// gan_start_weight · MSE(G(0) / dist_scale, 0) + gan_speed_weight · MSE((|dG/dt(0)| - ṽ) /
// speed_scale): the trajectory starts at the ego, at the speed it is conditioned on.
StepLog Trainer::step_gan(const Stage&, Tensors& t, const Optimizers& opts, std::int64_t) {
  auto& g = net_->dec[0];
  auto& d = net_->critic;
  auto& og = *opts[0];
  auto& od = *opts[1];
  const auto flat = [&](const Tensor& pts, const Tensor& v) {
    return torch::cat({(pts / o_.dist_scale_m).reshape({pts.size(0), -1}), (v / o_.speed_scale_mps).unsqueeze(1)}, 1);
  };
  const auto clip = [&](torch::nn::Module& m) {
    if (o_.gan_clip > 0) torch::nn::utils::clip_grad_value_(m.parameters(), o_.gan_clip);
  };
  const std::int64_t chunks = o_.n_critic;
  const std::int64_t per = std::max<std::int64_t>(1, t.n / chunks);
  const auto flip = torch::where(torch::rand({t.n}, t.y.options()) < o_.gan_mirror, -1.0, 1.0);
  const auto y = torch::stack({t.y.select(2, 0), t.y.select(2, 1) * flip.unsqueeze(1)}, 2);
  StepLog l;
  const auto tq = t.t.slice(0, 0, 1);
  for (std::int64_t c = 0; c < chunks; ++c) {
    const auto lo = std::min(t.n - 1, c * per), hi = std::min(t.n, lo + per);
    const auto real = flat(y.slice(0, lo, hi), t.v.slice(0, lo, hi));
    const auto b = real.size(0);
    const auto z = torch::randn({b, o_.latent_dim}, real.options());
    const auto vt = torch::rand({b}, real.options()) * vmax_;
    Tensor fake;
    {
      torch::NoGradGuard ng;
      fake = flat(g->forward(tq.expand({b, tq.size(1)}), z, vt), vt);
    }
    const auto gp = nn::gradient_penalty([&](const Tensor& x) { return d->forward(x); }, real, fake);
    const auto wd = d->forward(real).mean() - d->forward(fake).mean();
    const auto loss = -wd + o_.gp_weight * gp;
    od.zero_grad();
    backward_into(loss, d->parameters());
    clip(*d);
    od.step();
    l.penalty = gp.item<double>();
    l.risk = wd.item<double>();  // Wasserstein estimate
  }
  const auto b = per;
  const auto z = torch::randn({b, o_.latent_dim}, t.v.options());
  const auto vt = torch::rand({b}, t.v.options()) * vmax_;
  const auto adv = -d->forward(flat(g->forward(tq.expand({b, tq.size(1)}), z, vt), vt)).mean();
  const auto s0 = nn::start_state(g, z, vt);
  const auto start = (s0.pos / o_.dist_scale_m).pow(2).mean();
  const auto speed = ((s0.vel.norm(2, 1) - vt) / o_.speed_scale_mps).pow(2).mean();
  const auto gl = adv + o_.gan_start_weight * start + o_.gan_speed_weight * speed;
  og.zero_grad();
  backward_into(gl, g->parameters());
  clip(*g);
  og.step();
  l.loss = comm_->average(gl.item<double>());
  l.risk = comm_->average(l.risk);
  l.penalty = comm_->average(l.penalty);
  l.lambda = o_.gp_weight;
  l.extra = comm_->average(start.item<double>());
  l.extra_name = "start_mse";
  l.extra2 = comm_->average(speed.item<double>());
  l.extra2_name = "speed_mse";
  return l;
}

// Σ_e R^e (+ λ P^e with the NIRM penalty w.r.t. the decoder) over the environments of the
// batch; e2e-nt, e2e-nt-nirm, random-nt-nirm, mixstyle, dal, rip members and stage 3.
StepLog Trainer::step_regress(const Stage& st, Tensors& t, const Optimizers& opts, std::int64_t step) {
  auto& enc = net_->enc[st.member];
  auto& dec = net_->dec[st.member];
  const auto f = enc->features(t.img);
  const auto z = enc->head(f, t.kin);
  const auto pred = dec->forward(t.t, z, t.v);
  const auto dparams = dec->parameters();
  const double lm = st.info.nirm ? lam(step) : 0.0;
  const bool mean_norm = o_.penalty_norm == PenaltyNorm::kMean;
  Tensor loss = torch::zeros({}, pred.options());
  StepLog l;
  const auto rows = env_rows(t);
  for (const auto& r : rows) {
    const auto re = nn::risk(pred.index_select(0, r), t.y.index_select(0, r), t.head.index_select(0, r),
                             t.mask.index_select(0, r), o_.alpha, o_.dist_scale_m);
    loss = loss + re;
    l.risk += re.item<double>() / double(rows.size());
    if (st.info.nirm) {
      const auto pe = nn::grad_norm_penalty(re, dparams, mean_norm);
      loss = loss + lm * pe;
      l.penalty += pe.item<double>() / double(rows.size());
    }
  }
  if (net_->domain) {
    const auto logits = net_->domain->forward(nn::gradient_reversal(f, 1.0));
    const auto ce = torch::nn::functional::cross_entropy(logits, t.env);
    loss = loss + o_.dal_weight * ce;
    l.extra = ce.item<double>();
    l.extra_name = "domain_ce";
  }
  std::vector<Tensor> params = enc->parameters();
  if (st.info.train_decoder) params.insert(params.end(), dparams.begin(), dparams.end());
  if (net_->domain) {
    const auto p = net_->domain->parameters();
    params.insert(params.end(), p.begin(), p.end());
  }
  opts[0]->zero_grad();
  backward_into(loss, params);
  opts[0]->step();
  l.loss = comm_->average(loss.item<double>());
  l.risk = comm_->average(l.risk);
  l.penalty = comm_->average(l.penalty);
  l.lambda = lm;
  return l;
}

StepLog Trainer::step_pretrain(const Stage&, Tensors& t, const Optimizers& opts, std::int64_t) {
  auto& enc = net_->enc[0];
  const auto target = latents_.index_select(0, t.sample);
  const auto loss = torch::mse_loss(enc->forward(t.img, t.kin), target);
  opts[0]->zero_grad();
  backward_into(loss, enc->parameters());
  opts[0]->step();
  StepLog l;
  l.loss = l.risk = comm_->average(loss.item<double>());
  return l;
}

// IRMv1 over the environments of the batch: Σ_e R^e(1·f) + λ (∂R^e(w·f)/∂w at w = 1)², where
// risk_e(r, w) is environment e's risk (rows r) of the prediction scaled by the dummy w.
template <typename RiskOf>
StepLog Trainer::irmv1_step(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step, const torch::TensorOptions& to,
                            RiskOf&& risk_e) {
  auto& enc = net_->enc[0];
  Tensor loss = torch::zeros({}, to);
  StepLog l;
  const double lm = lam(step);
  const auto rows = env_rows(t);
  for (const auto& r : rows) {
    const auto risk_of = [&](const Tensor& w) { return risk_e(r, w); };
    const Tensor re = risk_of(torch::ones({}, to));
    const Tensor pe = nn::irmv1_penalty(risk_of, to);
    loss = loss + re + lm * pe;
    l.risk += re.item<double>() / double(rows.size());
    l.penalty += pe.item<double>() / double(rows.size());
  }
  opt.zero_grad();
  backward_into(loss, enc->parameters());
  opt.step();
  l.loss = comm_->average(loss.item<double>());
  l.risk = comm_->average(l.risk);
  l.penalty = comm_->average(l.penalty);
  l.lambda = lm;
  return l;
}

StepLog Trainer::step_traj_irm(const Stage&, Tensors& t, const Optimizers& opts, std::int64_t step) {
  const auto out = net_->enc[0]->forward(t.img, t.kin).view({t.n, -1, 2}) * o_.dist_scale_m;
  return irmv1_step(t, *opts[0], step, out.options(), [&](const Tensor& r, const Tensor& w) {
    return nn::risk(w * out.index_select(0, r), t.y.index_select(0, r), t.head.index_select(0, r),
                    t.mask.index_select(0, r), o_.alpha, o_.dist_scale_m);
  });
}

StepLog Trainer::step_latent_irm(const Stage&, Tensors& t, const Optimizers& opts, std::int64_t step) {
  const auto zp = net_->enc[0]->forward(t.img, t.kin);
  const auto target = latents_.index_select(0, t.sample);
  return irmv1_step(t, *opts[0], step, zp.options(), [&](const Tensor& r, const Tensor& w) {
    return torch::mse_loss(w * zp.index_select(0, r), target.index_select(0, r));
  });
}

// DIVA (Ilse et al. 2020, eq. 4) with the class label replaced by the trajectory: minimises
//   E[-log p(x | z_d, z_x, z_y)] + β (KL(q(z_d|x) || p(z_d|d)) + KL(q(z_x|x) || p(z_x))
//   + KL(q(z_y|x) || p(z_y|y))) + α_d CE(q(d|z_d), d) + α_y R(G(t, z_y, v), y)
// per sample (one reparameterised draw of each z), averaged over the batch. The pixel
// likelihood is Gaussian (σ = diva_recon_sigma) on the input average-pooled by
// diva_recon_downsample; β warms up linearly over diva_beta_warmup steps.
StepLog Trainer::step_diva(const Stage&, Tensors& t, const Optimizers& opts, std::int64_t step) {
  namespace F = torch::nn::functional;
  auto& n = *net_;
  using nn::DiagGaussian;
  const auto qy = DiagGaussian::split(n.enc[0]->forward(t.img, t.kin));
  const auto qd = DiagGaussian::split(n.qd->forward(t.img, t.kin));
  const auto qx = DiagGaussian::split(n.qx->forward(t.img, t.kin));
  const auto zy = qy.sample(), zd = qd.sample(), zx = qx.sample();

  const auto onehot = F::one_hot(t.env, n.cd->options.out_features()).to(zd.scalar_type());
  const auto pd = DiagGaussian::split(n.pd->forward(onehot));
  const auto yin = torch::cat({(t.y / o_.dist_scale_m * t.mask.unsqueeze(2)).reshape({t.n, -1}), t.mask,
                               (t.v / o_.speed_scale_mps).unsqueeze(1)},
                              1);
  const auto py = DiagGaussian::split(n.py->forward(yin));

  const auto recon = n.px->forward(torch::cat({zy, zd, zx}, 1));
  const auto target = F::adaptive_avg_pool2d(t.img, F::AdaptiveAvgPool2dFuncOptions({recon.size(2), recon.size(3)}));
  const auto nll = (0.5 * ((recon - target) / o_.diva_recon_sigma).pow(2)).sum({1, 2, 3});
  const auto kl = nn::gaussian_kl(qd, pd) + nn::gaussian_kl(qx, {}) + nn::gaussian_kl(qy, py);
  const auto ce = F::cross_entropy(n.cd->forward(zd), t.env);
  const auto r = nn::risk(n.dec[0]->forward(t.t, zy, t.v), t.y, t.head, t.mask, o_.alpha, o_.dist_scale_m);
  const double beta = o_.diva_beta_warmup > 0
                          ? o_.diva_beta * std::min(1.0, double(step + 1) / double(o_.diva_beta_warmup))
                          : o_.diva_beta;
  const auto loss = (nll + beta * kl).mean() + o_.diva_alpha_d * ce + o_.diva_alpha_y * r;
  opts[0]->zero_grad();
  backward_into(loss, n.parameters());
  opts[0]->step();
  StepLog l;
  l.loss = comm_->average(loss.item<double>());
  l.risk = comm_->average(r.item<double>());
  l.penalty = comm_->average(kl.mean().item<double>());  // the KL terms
  l.lambda = beta;
  l.extra = comm_->average(ce.item<double>());
  l.extra_name = "domain_ce";
  l.extra2 = comm_->average(nll.mean().item<double>());
  l.extra2_name = "recon_nll";
  return l;
}

}  // namespace dgkit::train::detail
