// Net: the modules of each method; batches as tensors; predictions of a batch.
#include "net.hpp"

#include <map>

#include "dgkit/core/error.hpp"
#include "dgkit/train/train.hpp"

namespace dgkit::train {

nn::EncoderConfig nn::encoder_config(const TrainOptions& o) {
  const MethodInfo& m = method_info(o.method);
  nn::EncoderConfig ec;
  ec.in_channels = sample::input_channels(o.uses_camera(), o.uses_route());
  ec.in_height = o.image_height;
  ec.in_width = o.image_width;
  ec.channels = o.encoder_channels;
  ec.kernels = o.encoder_kernels;
  ec.strides = o.encoder_strides;
  ec.fc = o.encoder_fc;
  ec.pool = name_of(o.encoder_pool);
  // points head: the 2K points directly; diva: q(z_y | x) as (mean, log variance).
  ec.out = m.points_head ? 2 * o.future_points : m.diva ? 2 * o.latent_dim : o.latent_dim;
  ec.norm = name_of(o.norm);
  ec.channels_last = o.norm != Norm::kGroup;  // measured: faster with batch norm or none, slower with group norm
  ec.speed_scale_mps = o.speed_scale_mps;
  ec.kinematic_inputs = o.kinematics == train::Kinematics::kNone         ? 0
                        : o.kinematics == train::Kinematics::kSpeedAccel ? 2
                        : o.kinematics == train::Kinematics::kHistory    ? 1 + 2 * o.history_points
                                                                         : 1;
  ec.history_points = o.kinematics == train::Kinematics::kHistory ? o.history_points : 0;
  ec.accel_scale_mps2 = o.accel_scale_mps2;
  ec.mixstyle = m.mixstyle;
  ec.mixstyle_p = o.mixstyle_p;
  ec.mixstyle_alpha = o.mixstyle_alpha;
  return ec;
}

std::shared_ptr<Dataset> open_dataset(const std::filesystem::path& dir, const std::string& poses, bool check_images) {
  ReadOptions ro;
  ro.verify_checksums = false;
  ro.check_images = check_images;
  auto ds = std::make_shared<Dataset>(read_dataset(dir, ro));
  if (!poses.empty()) *ds = apply_pose_set(std::move(*ds), poses);
  return ds;
}

std::vector<std::shared_ptr<const Dataset>> open_datasets(const std::vector<std::filesystem::path>& dirs,
                                                          const std::string& poses, bool check_images) {
  if (dirs.empty()) throw UsageError("no dataset given (--dataset DIR)");
  std::vector<std::shared_ptr<const Dataset>> out;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (std::filesystem::weakly_canonical(dirs[i]) == std::filesystem::weakly_canonical(dirs[j]))
        throw UsageError("--dataset " + dirs[i].string() + " is given twice");
    out.push_back(open_dataset(dirs[i], poses, check_images));
  }
  return out;
}

namespace detail {

using torch::Tensor;

namespace {

// False for a method whose decoder is never trained (random-nt-nirm's frozen random G): its
// output layer must stay random, since started at zero it would give the base whatever z is.
bool trains_decoder(const MethodInfo& m) {
  for (const auto& s : m.stages)
    if (s.kind != StepKind::kRegress || s.train_decoder) return true;
  return false;
}

}  // namespace

NetImpl::NetImpl(const TrainOptions& o, int n_envs) : info(&method_info(o.method)) {
  const nn::Scales sc{o.time_scale_s, o.dist_scale_m, o.speed_scale_mps, o.decoder_base != DecoderBase::kNone,
                      o.decoder_base == DecoderBase::kCa && trains_decoder(*info)};
  const nn::EncoderConfig ec = nn::encoder_config(o);
  const int members = info->ensemble ? o.rip_k : 1;
  for (int k = 0; k < members; ++k) {
    enc.push_back(register_module("enc" + std::to_string(k), nn::Encoder(ec)));
    if (!info->points_head)
      dec.push_back(register_module("dec" + std::to_string(k), nn::Decoder(o.latent_dim, o.decoder_width, sc)));
  }
  if (info->critic) critic = register_module("critic", nn::Critic(o.future_points, o.critic_width));
  if (info->domain_head)
    domain = register_module("domain", nn::DomainHead(enc[0]->feature_dim(), o.encoder_fc, std::max(2, n_envs)));
  if (info->diva) {
    // Ilse et al. 2020: q(z_d|x), q(z_x|x) beside enc0 = q(z_y|x); learned priors p(z_d|d),
    // p(z_y|y) (y = the ground-truth future and speed), p(z_x) = N(0, I); p(x|z_d,z_x,z_y);
    // the auxiliary heads q(d|z_d) and, for y, the trajectory decoder dec0 = G(t, z_y, v).
    const int classes = std::max(2, n_envs);
    nn::EncoderConfig ed = ec, ex = ec;
    ed.out = 2 * o.diva_zd_dim;
    ex.out = 2 * o.diva_zx_dim;
    qd = register_module("qd", nn::Encoder(ed));
    qx = register_module("qx", nn::Encoder(ex));
    pd = register_module("pd", torch::nn::Linear(classes, 2 * o.diva_zd_dim));
    py = register_module(
        "py", torch::nn::Sequential(torch::nn::Linear(3 * o.future_points + 1, o.encoder_fc), torch::nn::ReLU(),
                                    torch::nn::Linear(o.encoder_fc, 2 * o.latent_dim)));
    cd = register_module("cd", torch::nn::Linear(o.diva_zd_dim, classes));
    px = register_module("px", nn::ImageDecoder(o.latent_dim + o.diva_zd_dim + o.diva_zx_dim, ec.in_channels,
                                                o.image_height / o.diva_recon_downsample,
                                                o.image_width / o.diva_recon_downsample, o.encoder_channels.back()));
    nn::init_weights(*pd);
    nn::init_weights(*py);
    nn::init_weights(*cd);
  }
}

Tensor NetImpl::latent(std::size_t k, const Tensor& img, const Tensor& v) {
  const auto out = enc[k]->forward(img, v);
  return qd ? nn::DiagGaussian::split(out).mean : out;
}

Tensor ca_offset(const Tensor& t, const Tensor& v, const Tensor& a) {
  const auto v1 = v.unsqueeze(1), a1 = a.unsqueeze(1);
  // Braking: the distance stops growing at t_stop = v / -a.
  const auto t_stop = torch::where(a1 < 0, v1 / (-a1).clamp_min(1e-6), torch::full_like(v1, 1e9));
  const auto tt = torch::minimum(t, t_stop);
  const auto dx = v1 * tt + 0.5 * a1 * tt * tt - v1 * t;
  return torch::stack({dx, torch::zeros_like(dx)}, 2);
}

Tensors to_tensors(Batch& b, const std::vector<double>& times, const torch::Device& dev, const TrainOptions& o) {
  Tensors t;
  t.n = b.n;
  const auto f = torch::TensorOptions().dtype(torch::kFloat32);
  const auto l = torch::TensorOptions().dtype(torch::kInt64);
  if (!b.images.empty())
    t.img = torch::from_blob(b.images.data(), {b.n, b.channels, b.height, b.width}, f).to(dev, false, true);
  t.v = torch::from_blob(b.speed.data(), {b.n}, f).to(dev, false, true);
  t.a = torch::from_blob(b.accel.data(), {b.n}, f).to(dev, false, true);
  if (o.kinematics == train::Kinematics::kNone) {
    // the encoder's head takes no kinematic input (kin stays undefined)
  } else if (o.kinematics == train::Kinematics::kHistory) {
    const auto hist = torch::from_blob(b.history.data(), {b.n, 2 * std::int64_t(b.history_points)}, f);
    t.kin = torch::cat({t.v.unsqueeze(1), hist.to(dev, false, true)}, 1);
  } else {
    t.kin = o.kinematics == train::Kinematics::kSpeedAccel ? torch::stack({t.v, t.a}, 1) : t.v;
  }
  t.y = torch::from_blob(b.future.data(), {b.n, b.k, 2}, f).to(dev, false, true);
  t.head = torch::from_blob(b.heading.data(), {b.n, b.k}, f).to(dev, false, true);
  t.mask = torch::from_blob(b.mask.data(), {b.n, b.k}, f).to(dev, false, true);
  t.env = torch::from_blob(b.env.data(), {b.n}, l).to(dev, false, true);
  t.sample = torch::from_blob(b.sample.data(), {b.n}, l).to(dev, false, true);
  std::vector<float> tv(times.begin(), times.end());
  t.t = torch::from_blob(tv.data(), {1, b.k}, f).to(dev, false, true).expand({b.n, b.k});
  if (o.decoder_base == DecoderBase::kCa) {
    t.base = ca_offset(t.t, t.v, t.a);
    t.y = t.y - t.base;
  }
  return t;
}

std::vector<Tensor> env_rows(const Tensors& t) {
  std::vector<Tensor> out;
  const auto env = t.env.to(torch::kCPU);
  const auto* e = env.data_ptr<std::int64_t>();
  std::map<std::int64_t, std::vector<std::int64_t>> rows;
  for (std::int64_t i = 0; i < t.n; ++i) rows[e[i]].push_back(i);
  for (auto& [k, r] : rows)
    out.push_back(torch::tensor(r, torch::TensorOptions().dtype(torch::kInt64)).to(t.env.device()));
  return out;
}

namespace {

// Worst-case model (Filos et al. 2020): the plan minimises the largest cost over the
// ensemble, optimised online with Adam (rip_steps, rip_lr) from the ensemble mean.
Tensor worst_case_plan(const Tensor& members, const TrainOptions& o) {
  const auto ens = members / o.dist_scale_m;  // [K, B, T, 2]
  auto plan = ens.mean(0).clone().requires_grad_(true);
  torch::optim::Adam opt({plan}, torch::optim::AdamOptions(o.rip_lr));
  for (int it = 0; it < o.rip_steps; ++it) {
    const auto cost = (plan.unsqueeze(0) - ens).pow(2).sum({2, 3});  // [K, B]
    const auto worst = std::get<0>(cost.max(0)).sum();
    opt.zero_grad();
    worst.backward();
    opt.step();
  }
  return plan.detach() * o.dist_scale_m;
}

}  // namespace

Tensor predict_batch(Net& net, const TrainOptions& o, const Tensors& t) {
  std::vector<Tensor> members;
  {
    torch::NoGradGuard ng;
    if (net->info->points_head) return net->enc[0]->forward(t.img, t.kin).view({t.n, -1, 2}) * o.dist_scale_m;
    for (std::size_t k = 0; k < net->enc.size(); ++k)
      members.push_back(net->dec[k]->forward(t.t, net->latent(k, t.img, t.kin), t.v));
  }
  if (members.size() == 1) return members[0];
  const auto all = torch::stack(members, 0);
  return net->info->ensemble ? worst_case_plan(all, o) : all.mean(0);
}

}  // namespace detail
}  // namespace dgkit::train
