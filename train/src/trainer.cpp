// The training stages of every dgtrain method, checkpoints, resume and prediction.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/progress.hpp"
#include "dgkit/core/runtime.hpp"
#include "dgkit/core/version.hpp"
#include "dgkit/train/loader.hpp"
#include "dgkit/train/nn.hpp"
#include "dgkit/train/train.hpp"
#include "dist.hpp"

namespace dgkit::train {

namespace fs = std::filesystem;
using torch::Tensor;

void set_threads(int threads) {
  const int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(n);
}

void init_runtime(int threads) {
  keep_freed_memory();
  set_threads(threads);
}

namespace {

// The loader options of a run: image size, route maps and the ground-truth future.
SourceOptions source_options_of(const TrainOptions& o, bool cache_images) {
  SourceOptions so;
  so.width = o.image_width;
  so.height = o.image_height;
  so.routemaps = o.routemaps;
  so.future = {o.future_points, o.horizon_s, o.max_gap_s};
  so.cache_images = cache_images;
  return so;
}

constexpr const char* kLast = "last.pt";
constexpr const char* kModel = "model.pt";
constexpr const char* kDecoder = "decoder.pt";
constexpr const char* kMetrics = "metrics.jsonl";

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

enum class Kind { kGan, kLatents, kPretrain, kE2E, kTrajIrm, kLatentIrm, kDiva };

struct Stage {
  std::string name;
  Kind kind;
  std::int64_t steps;
  int member = 0;           // ensemble member (rip)
  bool nirm = false;        // NIRM penalty (gradient w.r.t. the decoder's parameters)
  bool train_decoder = true;
};

std::vector<Stage> stages_of(const TrainOptions& o) {
  const auto& m = o.method;
  const auto gan = Stage{"gan", Kind::kGan, o.gan_steps_effective()};
  const auto lat = Stage{"latents", Kind::kLatents, 1};
  if (m == "ours")
    return {gan, lat, {"pretrain", Kind::kPretrain, o.pretrain_steps_effective()},
            {"finetune", Kind::kE2E, o.steps, 0, true, false}};
  if (m == "e2e-nt" || m == "mixstyle" || m == "dal") return {{"train", Kind::kE2E, o.steps}};
  if (m == "e2e-nt-nirm") return {{"train", Kind::kE2E, o.steps, 0, true, true}};
  if (m == "random-nt-nirm") return {{"train", Kind::kE2E, o.steps, 0, true, false}};
  if (m == "traj-irm") return {{"train", Kind::kTrajIrm, o.steps}};
  if (m == "latent-irmv1") return {gan, lat, {"train", Kind::kLatentIrm, o.steps}};
  if (m == "diva") return {{"train", Kind::kDiva, o.steps}};
  if (m == "rip") {
    std::vector<Stage> s;
    for (int k = 0; k < o.rip_k; ++k) s.push_back({"member" + std::to_string(k), Kind::kE2E, o.steps, k});
    return s;
  }
  throw UsageError("unknown method '" + m + "'");
}

// All modules of a method, registered under stable names (enc0, dec0, critic, domain).
struct NetImpl : torch::nn::Module {
  NetImpl(const TrainOptions& o, int n_envs) {
    const nn::Scales sc{o.time_scale_s, o.dist_scale_m, o.speed_scale_mps};
    nn::EncoderConfig ec;
    ec.channels = o.encoder_channels;
    ec.fc = o.encoder_fc;
    // traj-irm: the 2K points directly; diva: q(z_y | x) as (mean, log variance).
    ec.out = o.method == "traj-irm" ? 2 * o.future_points : o.method == "diva" ? 2 * o.latent_dim : o.latent_dim;
    ec.norm = o.norm;
    ec.speed_scale_mps = o.speed_scale_mps;
    ec.mixstyle = o.method == "mixstyle";
    ec.mixstyle_p = o.mixstyle_p;
    ec.mixstyle_alpha = o.mixstyle_alpha;
    const int members = o.method == "rip" ? o.rip_k : 1;
    for (int k = 0; k < members; ++k) {
      enc.push_back(register_module("enc" + std::to_string(k), nn::Encoder(ec)));
      if (o.method != "traj-irm")
        dec.push_back(register_module("dec" + std::to_string(k), nn::Decoder(o.latent_dim, o.decoder_width, sc)));
    }
    if (o.method == "ours" || o.method == "latent-irmv1")
      critic = register_module("critic", nn::Critic(o.future_points, o.critic_width));
    if (o.method == "dal")
      domain = register_module("domain", nn::DomainHead(o.encoder_channels.back(), o.encoder_fc, std::max(2, n_envs)));
    if (o.method == "diva") {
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
      py = register_module("py", torch::nn::Sequential(torch::nn::Linear(3 * o.future_points + 1, o.encoder_fc),
                                                       torch::nn::ReLU(),
                                                       torch::nn::Linear(o.encoder_fc, 2 * o.latent_dim)));
      cd = register_module("cd", torch::nn::Linear(o.diva_zd_dim, classes));
      px = register_module("px", nn::ImageDecoder(o.latent_dim + o.diva_zd_dim + o.diva_zx_dim, ec.in_channels,
                                                  o.image_height / o.diva_recon_downsample,
                                                  o.image_width / o.diva_recon_downsample,
                                                  o.encoder_channels.back()));
    }
  }
  // The latent the decoder of member k reads for an image (the mean of q(z_y|x) for diva).
  Tensor latent(std::size_t k, const Tensor& img, const Tensor& v) {
    const auto out = enc[k]->forward(img, v);
    return qd ? nn::DiagGaussian::split(out).mean : out;
  }
  std::vector<nn::Encoder> enc;
  std::vector<nn::Decoder> dec;
  nn::Critic critic{nullptr};
  nn::DomainHead domain{nullptr};
  nn::Encoder qd{nullptr}, qx{nullptr};
  torch::nn::Linear pd{nullptr}, cd{nullptr};
  torch::nn::Sequential py{nullptr};
  nn::ImageDecoder px{nullptr};
};
TORCH_MODULE(Net);

struct Meta {
  std::string method;
  int stage_index = 0;
  std::string stage;
  std::int64_t step = 0;   // steps done within the stage
  std::int64_t total = 0;  // steps done in all stages
  int n_envs = 1;
  nlohmann::json options;
  std::string manifest_sha256;
  nlohmann::json provenance;
  std::vector<std::string> envs;
  nlohmann::json to_json() const {
    return {{"method", method}, {"stage_index", stage_index}, {"stage", stage}, {"step", step},
            {"total_steps", total}, {"n_envs", n_envs}, {"envs", envs}, {"options", options},
            {"dgkit_version", kVersion}, {"dataset_manifest_sha256", manifest_sha256},
            {"provenance", provenance}};
  }
  static Meta from_json(const nlohmann::json& j) {
    Meta m;
    m.method = j.at("method");
    m.stage_index = j.at("stage_index");
    m.stage = j.at("stage");
    m.step = j.at("step");
    m.total = j.at("total_steps");
    m.n_envs = j.at("n_envs");
    m.envs = j.at("envs").get<std::vector<std::string>>();
    m.options = j.at("options");
    m.manifest_sha256 = j.at("dataset_manifest_sha256");
    m.provenance = j.value("provenance", nlohmann::json::object());
    return m;
  }
};

std::string save_bytes(const Meta& meta, Net& net, const std::vector<torch::optim::Optimizer*>& opts) {
  torch::serialize::OutputArchive a;
  a.write("meta", c10::IValue(meta.to_json().dump()));
  torch::serialize::OutputArchive n;
  net->save(n);
  a.write("net", n);
  for (std::size_t i = 0; i < opts.size(); ++i) {
    torch::serialize::OutputArchive o;
    opts[i]->save(o);
    a.write("opt" + std::to_string(i), o);
  }
  std::ostringstream out;
  a.save_to(out);
  return out.str();
}

torch::serialize::InputArchive open_archive(const fs::path& file) {
  if (!fs::exists(file)) throw DataError(file.string(), 0, "checkpoint not found");
  torch::serialize::InputArchive a;
  try {
    a.load_from(file.string());
  } catch (const c10::Error& e) {
    throw DataError(file.string(), 0, "not a dgtrain checkpoint (" + std::string(e.what_without_backtrace()) + ")");
  }
  return a;
}

Meta read_meta(torch::serialize::InputArchive& a, const fs::path& file) {
  c10::IValue v;
  if (!a.try_read("meta", v) || !v.isString())
    throw DataError(file.string(), 0, "not a dgtrain checkpoint (no metadata)");
  try {
    return Meta::from_json(nlohmann::json::parse(v.toStringRef()));
  } catch (const nlohmann::json::exception& e) {
    throw DataError(file.string(), 0, std::string("bad checkpoint metadata: ") + e.what());
  }
}

TrainOptions options_of(const Meta& m, const fs::path& file) {
  TrainOptions o;
  try {
    apply_json(o, m.options, file.string());
  } catch (const UsageError& e) {
    throw DataError(file.string(), 0, e.what());
  }
  return o;
}

torch::Device device_of(const std::string& d) {
  if (d == "cuda") {
    if (!torch::cuda::is_available())
      throw UsageError("--device cuda: CUDA is not available (this LibTorch has no CUDA support or no GPU "
                       "is visible); use --device cpu");
    return torch::Device(torch::kCUDA);
  }
  return torch::Device(torch::kCPU);
}

// A batch as tensors on the device.
struct Tensors {
  Tensor img, v, t, y, head, mask, env, sample;
  std::int64_t n = 0;
};

Tensors to_tensors(Batch& b, const std::vector<double>& times, const torch::Device& dev) {
  Tensors t;
  t.n = b.n;
  const auto f = torch::TensorOptions().dtype(torch::kFloat32);
  const auto l = torch::TensorOptions().dtype(torch::kInt64);
  if (!b.images.empty()) t.img = torch::from_blob(b.images.data(), {b.n, b.channels, b.height, b.width}, f).to(dev, false, true);
  t.v = torch::from_blob(b.speed.data(), {b.n}, f).to(dev, false, true);
  t.y = torch::from_blob(b.future.data(), {b.n, b.k, 2}, f).to(dev, false, true);
  t.head = torch::from_blob(b.heading.data(), {b.n, b.k}, f).to(dev, false, true);
  t.mask = torch::from_blob(b.mask.data(), {b.n, b.k}, f).to(dev, false, true);
  t.env = torch::from_blob(b.env.data(), {b.n}, l).to(dev, false, true);
  t.sample = torch::from_blob(b.sample.data(), {b.n}, l).to(dev, false, true);
  std::vector<float> tv(times.begin(), times.end());
  t.t = torch::from_blob(tv.data(), {1, b.k}, f).to(dev, false, true).expand({b.n, b.k});
  return t;
}

// Row indices of each environment present in the batch (ascending env id).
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

struct StepLog {
  double loss = 0, risk = 0, penalty = 0, lambda = 0, extra = 0, extra2 = 0;
  const char* extra_name = nullptr;
  const char* extra2_name = nullptr;
};

class Trainer {
 public:
  Trainer(const TrainOptions& o, const RunOptions& r) : o_(o), r_(r), dev_(device_of(o.device)) {}
  RunResult run();

 private:
  void log(const std::string& s) const {
    if (r_.info && comm_->rank() == 0) r_.info(s);
  }
  double lam(std::int64_t step) const {
    if (o_.lambda_warmup <= 0) return o_.lambda;
    return o_.lambda * std::min(1.0, double(step + 1) / double(o_.lambda_warmup));
  }
  void backward_into(const Tensor& loss, const std::vector<Tensor>& params) {
    torch::autograd::backward({loss}, {}, c10::nullopt, false, params);
    comm_->average_gradients(params);
  }
  void write_checkpoint(const Stage& st, std::int64_t step, const std::vector<torch::optim::Optimizer*>& opts);
  void finish_stage(const Stage& st, int si);
  void append_metrics(const Stage& st, std::int64_t step, const StepLog& l, double step_s, double wait_s);
  void load_or_compute_latents();
  StepLog step_gan(Tensors& t, torch::optim::Optimizer& og, torch::optim::Optimizer& od, std::int64_t step);
  StepLog step_e2e(const Stage& st, Tensors& t, torch::optim::Optimizer& opt, std::int64_t step);
  StepLog step_pretrain(Tensors& t, torch::optim::Optimizer& opt);
  template <typename RiskOf>
  StepLog irmv1_step(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step,
                     const torch::TensorOptions& to, RiskOf&& risk_e);
  StepLog step_traj_irm(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step);
  StepLog step_latent_irm(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step);
  StepLog step_diva(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step);

  TrainOptions o_;
  RunOptions r_;
  torch::Device dev_;
  std::unique_ptr<detail::Comm> comm_;
  std::shared_ptr<const DataSource> src_;
  Net net_{nullptr};
  Meta meta_;
  std::vector<Stage> stages_;
  Tensor latents_;  // [N, L] for the training samples
  double vmax_ = 0;
  std::int64_t total_ = 0;
};

void Trainer::write_checkpoint(const Stage& st, std::int64_t step, const std::vector<torch::optim::Optimizer*>& opts) {
  if (comm_->rank() != 0) return;
  meta_.stage = st.name;
  meta_.step = step;
  meta_.total = total_;
  write_file_atomic(r_.run_dir / kLast, save_bytes(meta_, net_, opts));
}

// The stage-end copies of last.pt (decoder.pt after gan, stages/<i>-<stage>.pt), atomic.
void Trainer::finish_stage(const Stage& st, int si) {
  if (comm_->rank() != 0) return;
  const std::string bytes = read_file(r_.run_dir / kLast);
  if (st.kind == Kind::kGan) write_file_atomic(r_.run_dir / kDecoder, bytes);
  fs::create_directories(r_.run_dir / "stages");
  write_file_atomic(r_.run_dir / "stages" / (std::to_string(si) + "-" + st.name + ".pt"), bytes);
}

void Trainer::append_metrics(const Stage& st, std::int64_t step, const StepLog& l, double step_s, double wait_s) {
  if (comm_->rank() != 0) return;
  nlohmann::ordered_json j{{"stage", st.name}, {"step", step}, {"total_step", total_}, {"loss", l.loss},
                           {"risk", l.risk}, {"penalty", l.penalty}, {"lambda", l.lambda}};
  if (l.extra_name) j[l.extra_name] = l.extra;
  if (l.extra2_name) j[l.extra2_name] = l.extra2;
  j["step_ms"] = step_s * 1e3;
  j["wait_ms"] = wait_s * 1e3;
  std::ofstream out(r_.run_dir / kMetrics, std::ios::app);
  out << j.dump() << "\n";
}

StepLog Trainer::step_gan(Tensors& t, torch::optim::Optimizer& og, torch::optim::Optimizer& od, std::int64_t) {
  auto& g = net_->dec[0];
  auto& d = net_->critic;
  const auto flat = [&](const Tensor& pts, const Tensor& v) {
    return torch::cat({(pts / o_.dist_scale_m).reshape({pts.size(0), -1}), (v / o_.speed_scale_mps).unsqueeze(1)}, 1);
  };
  const std::int64_t chunks = o_.n_critic;
  const std::int64_t per = std::max<std::int64_t>(1, t.n / chunks);
  StepLog l;
  const auto tq = t.t.slice(0, 0, 1);
  for (std::int64_t c = 0; c < chunks; ++c) {
    const auto lo = std::min(t.n - 1, c * per), hi = std::min(t.n, lo + per);
    const auto real = flat(t.y.slice(0, lo, hi), t.v.slice(0, lo, hi));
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
    od.step();
    l.penalty = gp.item<double>();
    l.risk = wd.item<double>();  // Wasserstein estimate
  }
  const auto b = per;
  const auto z = torch::randn({b, o_.latent_dim}, t.v.options());
  const auto vt = torch::rand({b}, t.v.options()) * vmax_;
  const auto gl = -d->forward(flat(g->forward(tq.expand({b, tq.size(1)}), z, vt), vt)).mean();
  og.zero_grad();
  backward_into(gl, g->parameters());
  og.step();
  l.loss = comm_->average(gl.item<double>());
  l.risk = comm_->average(l.risk);
  l.penalty = comm_->average(l.penalty);
  l.lambda = o_.gp_weight;
  return l;
}

StepLog Trainer::step_e2e(const Stage& st, Tensors& t, torch::optim::Optimizer& opt, std::int64_t step) {
  auto& enc = net_->enc[st.member];
  auto& dec = net_->dec[st.member];
  const auto f = enc->features(t.img);
  const auto z = enc->head(f, t.v);
  const auto pred = dec->forward(t.t, z, t.v);
  const auto dparams = dec->parameters();
  const double lm = st.nirm ? lam(step) : 0.0;
  Tensor loss = torch::zeros({}, pred.options());
  StepLog l;
  const auto rows = env_rows(t);
  for (const auto& r : rows) {
    const auto re = nn::risk(pred.index_select(0, r), t.y.index_select(0, r), t.head.index_select(0, r),
                             t.mask.index_select(0, r), o_.alpha, o_.dist_scale_m);
    loss = loss + re;
    l.risk += re.item<double>() / double(rows.size());
    if (st.nirm) {
      const auto pe = nn::grad_norm_penalty(re, dparams);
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
  if (st.train_decoder) params.insert(params.end(), dparams.begin(), dparams.end());
  if (net_->domain) {
    const auto p = net_->domain->parameters();
    params.insert(params.end(), p.begin(), p.end());
  }
  opt.zero_grad();
  backward_into(loss, params);
  opt.step();
  l.loss = comm_->average(loss.item<double>());
  l.risk = comm_->average(l.risk);
  l.penalty = comm_->average(l.penalty);
  l.lambda = lm;
  return l;
}

StepLog Trainer::step_pretrain(Tensors& t, torch::optim::Optimizer& opt) {
  auto& enc = net_->enc[0];
  const auto target = latents_.index_select(0, t.sample);
  const auto loss = torch::mse_loss(enc->forward(t.img, t.v), target);
  opt.zero_grad();
  backward_into(loss, enc->parameters());
  opt.step();
  StepLog l;
  l.loss = l.risk = comm_->average(loss.item<double>());
  return l;
}

// IRMv1 over the environments of the batch: Σ_e R^e(1·f) + λ (∂R^e(w·f)/∂w at w = 1)², where
// risk_e(r, w) is environment e's risk (rows r) of the prediction scaled by the dummy w.
template <typename RiskOf>
StepLog Trainer::irmv1_step(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step,
                            const torch::TensorOptions& to, RiskOf&& risk_e) {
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

StepLog Trainer::step_traj_irm(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step) {
  const auto out = net_->enc[0]->forward(t.img, t.v).view({t.n, -1, 2}) * o_.dist_scale_m;
  return irmv1_step(t, opt, step, out.options(), [&](const Tensor& r, const Tensor& w) {
    return nn::risk(w * out.index_select(0, r), t.y.index_select(0, r), t.head.index_select(0, r),
                    t.mask.index_select(0, r), o_.alpha, o_.dist_scale_m);
  });
}

StepLog Trainer::step_latent_irm(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step) {
  const auto zp = net_->enc[0]->forward(t.img, t.v);
  const auto target = latents_.index_select(0, t.sample);
  return irmv1_step(t, opt, step, zp.options(), [&](const Tensor& r, const Tensor& w) {
    return torch::mse_loss(w * zp.index_select(0, r), target.index_select(0, r));
  });
}

// DIVA (Ilse et al. 2020, eq. 4) with the class label replaced by the trajectory: minimises
//   E[-log p(x | z_d, z_x, z_y)] + β (KL(q(z_d|x) || p(z_d|d)) + KL(q(z_x|x) || p(z_x))
//   + KL(q(z_y|x) || p(z_y|y))) + α_d CE(q(d|z_d), d) + α_y R(G(t, z_y, v), y)
// per sample (one reparameterised draw of each z), averaged over the batch. The pixel
// likelihood is Gaussian (σ = diva_recon_sigma) on the input average-pooled by
// diva_recon_downsample; β warms up linearly over diva_beta_warmup steps.
StepLog Trainer::step_diva(Tensors& t, torch::optim::Optimizer& opt, std::int64_t step) {
  namespace F = torch::nn::functional;
  auto& n = *net_;
  using nn::DiagGaussian;
  const auto qy = DiagGaussian::split(n.enc[0]->forward(t.img, t.v));
  const auto qd = DiagGaussian::split(n.qd->forward(t.img, t.v));
  const auto qx = DiagGaussian::split(n.qx->forward(t.img, t.v));
  const auto zy = qy.sample(), zd = qd.sample(), zx = qx.sample();

  const auto onehot = F::one_hot(t.env, n.cd->options.out_features()).to(zd.scalar_type());
  const auto pd = DiagGaussian::split(n.pd->forward(onehot));
  const auto yin = torch::cat({(t.y / o_.dist_scale_m * t.mask.unsqueeze(2)).reshape({t.n, -1}), t.mask,
                               (t.v / o_.speed_scale_mps).unsqueeze(1)}, 1);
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
  opt.zero_grad();
  backward_into(loss, n.parameters());
  opt.step();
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

// Stage 2: ẑ = argmin_z R(z, G_w0) + λ‖∇_w R‖² + λ2‖z‖² per environment chunk, cached on disk
// under the hash of the decoder checkpoint (and the options that change the result).
void Trainer::load_or_compute_latents() {
  const auto dec_file = r_.run_dir / kDecoder;
  // The decoder's weights, not the file's bytes: libtorch writes the optimiser state in no fixed
  // order, so the bytes of equal checkpoints differ (and a resumed run would miss the cache).
  const std::string dec_hash = parameters_digest(dec_file, "dec0.");
  const nlohmann::json key_j{{"decoder_weights_sha256", dec_hash}, {"dataset", meta_.manifest_sha256},
                             {"latent_steps", o_.latent_steps}, {"latent_lr", o_.latent_lr},
                             {"latent_lambda2", o_.latent_lambda2}, {"latent_batch", o_.latent_batch},
                             {"lambda", o_.lambda}, {"alpha", o_.alpha}, {"points", o_.future_points},
                             {"horizon_s", o_.horizon_s}, {"samples", src_->samples().size()}};
  const std::string kd = key_j.dump();
  const std::string key = sha256_hex({reinterpret_cast<const std::uint8_t*>(kd.data()), kd.size()}).substr(0, 16);
  const auto cache = r_.run_dir / "cache" / ("latents-" + key + ".pt");
  if (fs::exists(cache)) {
    torch::serialize::InputArchive a;
    a.load_from(cache.string());
    a.read("z", latents_);
    latents_ = latents_.to(dev_);
    log("latents: " + std::to_string(latents_.size(0)) + " from cache " + cache.filename().string());
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto& g = net_->dec[0];
  const auto gparams = g->parameters();
  const std::size_t n = src_->samples().size();
  auto z_all = torch::zeros({std::int64_t(n), o_.latent_dim});
  double last = 0;
  for (const auto& pool : src_->by_env()) {
    for (std::size_t lo = 0; lo < pool.size(); lo += std::size_t(o_.latent_batch)) {
      const std::vector<std::size_t> ids(pool.begin() + lo, pool.begin() + std::min(pool.size(), lo + o_.latent_batch));
      Batch b = make_batch(*src_, ids, false);
      Tensors t = to_tensors(b, src_->times(), dev_);
      auto z = torch::zeros({t.n, o_.latent_dim}, t.v.options()).requires_grad_(true);
      torch::optim::Adam opt({z}, torch::optim::AdamOptions(o_.latent_lr));
      for (int it = 0; it < o_.latent_steps; ++it) {
        const auto pred = g->forward(t.t, z, t.v);
        const auto r = nn::risk(pred, t.y, t.head, t.mask, o_.alpha, o_.dist_scale_m);
        const auto p = nn::grad_norm_penalty(r, gparams);
        const auto loss = r + o_.lambda * p + o_.latent_lambda2 * z.pow(2).sum(1).mean();
        opt.zero_grad();
        torch::autograd::backward({loss}, {}, c10::nullopt, false, {z});
        opt.step();
        last = r.item<double>();
      }
      z_all.index_copy_(0, t.sample.to(torch::kCPU), z.detach().to(torch::kCPU));
    }
  }
  latents_ = z_all.to(dev_);
  if (comm_->rank() == 0) {
    fs::create_directories(cache.parent_path());
    torch::serialize::OutputArchive a;
    a.write("z", z_all);
    a.write("key", c10::IValue(kd));
    std::ostringstream out;
    a.save_to(out);
    write_file_atomic(cache, out.str());
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log("latents: inferred " + std::to_string(n) + " in " + std::to_string(s) + " s (last risk " +
      std::to_string(last) + "), cached as " + cache.filename().string());
}

RunResult Trainer::run() {
  if (std::string e = o_.check(); !e.empty()) throw UsageError(e);
  comm_ = detail::make_comm(r_.dist);
  if (o_.batch % comm_->world() != 0 && comm_->world() > 1)
    throw UsageError("batch " + std::to_string(o_.batch) + " is not divisible by WORLD_SIZE " + std::to_string(comm_->world()));
  set_threads(o_.threads);

  ReadOptions ro;
  ro.verify_checksums = false;
  auto ds = std::make_shared<Dataset>(read_dataset(r_.dataset, ro));
  if (!o_.poses.empty()) *ds = apply_pose_set(std::move(*ds), o_.poses);
  const SourceOptions so = source_options_of(o_, o_.cache_images);
  src_ = std::make_shared<DataSource>(ds, so);
  if (r_.warn && comm_->rank() == 0)
    for (const auto& w : src_->warnings()) r_.warn(w);
  if (src_->samples().empty())
    throw DataError(r_.dataset.string(), 0, "no frame has a complete " + std::to_string(o_.horizon_s) + " s future to train on");
  if ((o_.method == "dal" || o_.method == "diva") && src_->envs().size() < 2 && r_.warn && comm_->rank() == 0)
    r_.warn(o_.method + ": the dataset has one environment; the domain classifier has nothing to separate");
  vmax_ = o_.max_speed_mps > 0 ? o_.max_speed_mps : std::max(1.0, src_->max_speed());

  fs::create_directories(r_.run_dir);
  if (comm_->rank() == 0) remove_stale_temporaries(r_.run_dir);  // of a killed run
  meta_.method = o_.method;
  meta_.options = to_json(o_);
  meta_.manifest_sha256 = sha256_file(r_.dataset / kManifestName);
  meta_.provenance = nlohmann::json::parse(r_.provenance_json);
  meta_.n_envs = int(src_->envs().size());
  meta_.envs = src_->envs();
  stages_ = stages_of(o_);

  torch::manual_seed(o_.seed);
  net_ = Net(o_, meta_.n_envs);
  net_->to(dev_);

  int stage0 = 0;
  std::int64_t step0 = 0;
  std::optional<torch::serialize::InputArchive> resume_archive;
  if (r_.resume) {
    const auto file = r_.run_dir / kLast;
    if (!fs::exists(file))
      throw UsageError("--resume: no checkpoint " + file.string() + " (start without --resume)");
    resume_archive = open_archive(file);
    Meta m = read_meta(*resume_archive, file);
    if (m.options != meta_.options) {
      std::string diff;
      for (auto it = meta_.options.begin(); it != meta_.options.end(); ++it)
        if (!m.options.contains(it.key()) || m.options[it.key()] != it.value()) {
          diff = it.key() + " (checkpoint " + (m.options.contains(it.key()) ? m.options[it.key()].dump() : "absent") +
                 ", now " + it.value().dump() + ")";
          break;
        }
      throw UsageError("--resume: options differ from the checkpoint's: " + diff);
    }
    if (m.manifest_sha256 != meta_.manifest_sha256)
      throw UsageError("--resume: the dataset differs from the one the checkpoint was trained on");
    torch::serialize::InputArchive na;
    resume_archive->read("net", na);
    net_->load(na);
    stage0 = m.stage_index;
    step0 = m.step;
    total_ = m.total;
    // Keep the metrics of the steps the checkpoint covers.
    if (comm_->rank() == 0 && fs::exists(r_.run_dir / kMetrics)) {
      std::ifstream in(r_.run_dir / kMetrics);
      std::string line, kept;
      while (std::getline(in, line))
        if (!line.empty()) {  // a kill may have torn the last line (written after the checkpoint)
          const auto j = nlohmann::json::parse(line, nullptr, false);
          if (j.is_object() && j.contains("total_step") && j["total_step"].is_number_integer() &&
              j["total_step"].get<std::int64_t>() <= total_)
            kept += line + "\n";
        }
      write_file_atomic(r_.run_dir / kMetrics, kept);
    }
    log("resuming at stage " + m.stage + ", step " + std::to_string(step0));
  } else if (comm_->rank() == 0) {
    write_file_atomic(r_.run_dir / kMetrics, std::string());
  }
  if (comm_->rank() == 0) {
    nlohmann::ordered_json cfg;
    cfg["options"] = nlohmann::ordered_json::parse(to_json_text(o_));
    cfg["dgkit_version"] = kVersion;
    cfg["dataset"] = fs::absolute(r_.dataset).string();
    cfg["dataset_manifest_sha256"] = meta_.manifest_sha256;
    cfg["envs"] = src_->envs();
    cfg["routemaps"] = src_->routemap_set();
    cfg["samples"] = src_->samples().size();
    cfg["provenance"] = nlohmann::ordered_json::parse(r_.provenance_json);
    write_file_atomic(r_.run_dir / "config.json", cfg.dump(2) + "\n");
  }

  RunResult res;
  double step_time = 0, wait_time = 0;
  std::int64_t timed = 0;
  for (int si = stage0; si < int(stages_.size()); ++si) {
    const Stage& st = stages_[si];
    meta_.stage_index = si;
    const std::int64_t first = si == stage0 ? step0 : 0;
    const bool needs_latents = st.kind == Kind::kPretrain || st.kind == Kind::kLatentIrm;
    if (st.kind == Kind::kLatents) {
      if (first == 0) {
        load_or_compute_latents();
        ++total_;
        write_checkpoint(st, 1, {});
      }
      continue;
    }
    if (needs_latents && !latents_.defined()) load_or_compute_latents();
    if (first >= st.steps && !(resume_archive && si == stage0)) continue;

    // Optimisers of the stage.
    std::vector<std::unique_ptr<torch::optim::Optimizer>> opts;
    const int m = st.member;
    if (st.kind == Kind::kGan) {
      opts.push_back(std::make_unique<torch::optim::Adam>(net_->dec[0]->parameters(),
          torch::optim::AdamOptions(o_.gan_lr).betas({0.5, 0.9})));
      opts.push_back(std::make_unique<torch::optim::Adam>(net_->critic->parameters(),
          torch::optim::AdamOptions(o_.gan_lr).betas({0.5, 0.9})));
    } else if (st.kind == Kind::kDiva) {
      opts.push_back(std::make_unique<torch::optim::Adam>(net_->parameters(), torch::optim::AdamOptions(o_.lr)));
    } else {
      std::vector<Tensor> p = net_->enc[m]->parameters();
      if (st.kind == Kind::kE2E && st.train_decoder) {
        const auto d = net_->dec[m]->parameters();
        p.insert(p.end(), d.begin(), d.end());
      }
      if (st.kind == Kind::kE2E && net_->domain) {
        const auto d = net_->domain->parameters();
        p.insert(p.end(), d.begin(), d.end());
      }
      opts.push_back(std::make_unique<torch::optim::Adam>(p, torch::optim::AdamOptions(o_.lr)));
    }
    std::vector<torch::optim::Optimizer*> optp;
    for (auto& x : opts) optp.push_back(x.get());
    if (resume_archive && si == stage0 && first > 0) {
      for (std::size_t i = 0; i < optp.size(); ++i) {
        torch::serialize::InputArchive oa;
        resume_archive->read("opt" + std::to_string(i), oa);
        optp[i]->load(oa);
      }
    }
    resume_archive.reset();
    if (first >= st.steps) {  // resumed at the stage's end: a kill may have come before its copies
      finish_stage(st, si);
      comm_->barrier();
      continue;
    }

    LoaderOptions lo;
    lo.batch = st.kind == Kind::kGan ? o_.batch * o_.n_critic : o_.batch;
    lo.threads = o_.loader_threads;
    lo.seed = mix(o_.seed ^ mix(std::uint64_t(si) + 1));
    lo.rank = comm_->rank();
    lo.world = comm_->world();
    lo.images = st.kind != Kind::kGan;
    if (comm_->world() > 1 && (lo.batch / std::max<std::size_t>(1, src_->envs().size())) % comm_->world() != 0)
      throw UsageError("batch per environment must be divisible by WORLD_SIZE " + std::to_string(comm_->world()));
    Loader loader(src_, lo, first);
    net_->train();
    log(st.name + ": steps " + std::to_string(first) + ".." + std::to_string(st.steps));
    Progress bar(o_.method + " " + st.name, st.steps - first, r_.progress && comm_->rank() == 0);
    for (std::int64_t step = first; step < st.steps; ++step) {
      const auto t0 = std::chrono::steady_clock::now();
      const double w0 = loader.wait_seconds();
      Batch b = loader.next();
      const double wait = loader.wait_seconds() - w0;
      torch::manual_seed(mix(o_.seed ^ mix(std::uint64_t(si) * 1000003ULL + std::uint64_t(step))));
      Tensors t = to_tensors(b, src_->times(), dev_);
      StepLog l;
      switch (st.kind) {
        case Kind::kGan: l = step_gan(t, *optp[0], *optp[1], step); break;
        case Kind::kE2E: l = step_e2e(st, t, *optp[0], step); break;
        case Kind::kPretrain: l = step_pretrain(t, *optp[0]); break;
        case Kind::kTrajIrm: l = step_traj_irm(t, *optp[0], step); break;
        case Kind::kLatentIrm: l = step_latent_irm(t, *optp[0], step); break;
        case Kind::kDiva: l = step_diva(t, *optp[0], step); break;
        case Kind::kLatents: break;
      }
      if (!std::isfinite(l.loss))
        throw DataError(r_.run_dir.string(), 0, st.name + " step " + std::to_string(step) + ": loss is not finite (" +
                        std::to_string(l.loss) + "); lower lr or lambda");
      ++total_;
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (step > first) {  // the first step includes warm-up
        step_time += dt;
        wait_time += wait;
        ++timed;
      }
      append_metrics(st, step, l, dt, wait);
      res.last_loss = l.loss;
      {
        char note[64];
        std::snprintf(note, sizeof note, "loss %.4g", l.loss);
        bar.set_note(note);
      }
      bar.tick();
      const bool last = step + 1 == st.steps;
      const bool stop = r_.stop_after >= 0 && total_ >= r_.stop_after;
      if (last || stop || (step + 1) % o_.checkpoint_every == 0) write_checkpoint(st, step + 1, optp);
      if (stop && !last) {
        res.stopped_early = true;
        break;
      }
    }
    bar.finish();
    if (res.stopped_early) break;
    finish_stage(st, si);
    comm_->barrier();
    if (r_.stop_after >= 0 && total_ >= r_.stop_after && si + 1 < int(stages_.size())) {
      res.stopped_early = true;
      break;
    }
  }
  res.steps = total_;
  res.step_seconds = timed > 0 ? step_time / double(timed) : 0.0;
  res.wait_share = step_time > 0 ? wait_time / step_time : 0.0;
  if (!res.stopped_early && comm_->rank() == 0) {
    meta_.stage = "done";
    meta_.stage_index = int(stages_.size());
    meta_.step = 0;
    meta_.total = total_;
    write_file_atomic(r_.run_dir / kModel, save_bytes(meta_, net_, {}));
    res.model = r_.run_dir / kModel;
  }
  return res;
}

}  // namespace

RunResult run_training(const TrainOptions& opts, const RunOptions& run) {
  Trainer t(opts, run);
  try {
    return t.run();
  } catch (const c10::Error& e) {
    throw std::runtime_error(std::string("libtorch: ") + e.what_without_backtrace());
  }
}

std::string checkpoint_meta(const fs::path& ckpt) {
  auto a = open_archive(ckpt);
  return read_meta(a, ckpt).to_json().dump(2);
}

std::string parameters_digest(const fs::path& ckpt, const std::string& prefix) {
  auto a = open_archive(ckpt);
  const Meta meta = read_meta(a, ckpt);
  Net net(options_of(meta, ckpt), meta.n_envs);
  torch::serialize::InputArchive na;
  a.read("net", na);
  net->load(na);
  std::map<std::string, Tensor> all;
  for (const auto& p : net->named_parameters(true)) all[p.key()] = p.value();
  for (const auto& b : net->named_buffers(true)) all[b.key()] = b.value();
  std::string bytes;
  for (const auto& [name, t] : all) {
    if (name.rfind(prefix, 0) != 0) continue;
    const auto c = t.to(torch::kCPU).contiguous();
    bytes += name;
    bytes.append(static_cast<const char*>(c.data_ptr()), c.numel() * c.element_size());
  }
  return sha256_hex({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
}

std::vector<PredictedTrajectory> predict(const PredictOptions& po, const std::function<void(const std::string&)>& warn) {
  auto a = open_archive(po.model);
  const Meta meta = read_meta(a, po.model);
  if (meta.stage != "done")
    throw UsageError("--model " + po.model.string() + ": training has not finished (stage " + meta.stage +
                     "); use the run's model.pt");
  TrainOptions o = options_of(meta, po.model);
  const auto dev = device_of(po.device);
  set_threads(po.threads);
  Net net(o, meta.n_envs);
  torch::serialize::InputArchive na;
  a.read("net", na);
  net->load(na);
  net->to(dev);
  net->eval();

  ReadOptions ro;
  ro.verify_checksums = false;
  auto ds = std::make_shared<Dataset>(read_dataset(po.dataset, ro));
  if (!po.poses.empty()) *ds = apply_pose_set(std::move(*ds), po.poses);
  const SourceOptions so = source_options_of(o, /*cache_images=*/false);
  DataSource src(ds, so, /*all_frames=*/true);
  if (warn)
    for (const auto& w : src.warnings()) warn(w);

  std::vector<PredictedTrajectory> out;
  const auto& samples = src.samples();
  for (std::size_t lo = 0; lo < samples.size(); lo += std::size_t(po.batch)) {
    std::vector<std::size_t> ids;
    for (std::size_t i = lo; i < std::min(samples.size(), lo + po.batch); ++i) ids.push_back(i);
    Batch b = make_batch(src, ids, true);
    Tensors t = to_tensors(b, src.times(), dev);
    Tensor pred;
    {
      torch::NoGradGuard ng;
      if (o.method == "traj-irm") {
        pred = net->enc[0]->forward(t.img, t.v).view({t.n, -1, 2}) * o.dist_scale_m;
      } else {
        std::vector<Tensor> members;
        for (std::size_t k = 0; k < net->enc.size(); ++k)
          members.push_back(net->dec[k]->forward(t.t, net->latent(k, t.img, t.v), t.v));
        pred = members[0];
        if (members.size() > 1) pred = torch::stack(members, 0);
      }
    }
    if (o.method == "rip" && pred.dim() == 4) {
      // Worst-case model (Filos et al. 2020): the plan minimises the largest cost over the
      // ensemble, optimised online with Adam (rip_steps, rip_lr).
      const auto ens = pred / o.dist_scale_m;  // [K, B, T, 2]
      auto plan = ens.mean(0).clone().requires_grad_(true);
      torch::optim::Adam opt({plan}, torch::optim::AdamOptions(o.rip_lr));
      for (int it = 0; it < o.rip_steps; ++it) {
        const auto cost = (plan.unsqueeze(0) - ens).pow(2).sum({2, 3});  // [K, B]
        const auto worst = std::get<0>(cost.max(0)).sum();
        opt.zero_grad();
        worst.backward();
        opt.step();
      }
      pred = plan.detach() * o.dist_scale_m;
    } else if (pred.dim() == 4) {
      pred = pred.mean(0);
    }
    pred = pred.to(torch::kCPU).contiguous();
    const auto* p = pred.data_ptr<float>();
    for (int j = 0; j < t.n; ++j) {
      const auto& ref = samples[ids[j]];
      const auto& seq = ds->sequences[ref.seq];
      PredictedTrajectory tr;
      tr.sequence = seq.info.name;
      tr.index = seq.frames[ref.frame].index;
      for (int k = 0; k < b.k; ++k) {
        tr.t.push_back(src.times()[k]);
        tr.x.push_back(p[(j * b.k + k) * 2]);
        tr.y.push_back(p[(j * b.k + k) * 2 + 1]);
      }
      out.push_back(std::move(tr));
    }
  }
  return out;
}

}  // namespace dgkit::train
