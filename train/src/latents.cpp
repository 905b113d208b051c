// Stage 2a: the latents ẑ that make the frozen GAN decoder reproduce each training future.
#include <chrono>
#include <sstream>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/fs.hpp"
#include "trainer.hpp"

namespace dgkit::train::detail {

namespace fs = std::filesystem;
using torch::Tensor;

// ẑ = argmin_z R(z, G_w0) + latent_lambda ‖∇_w R‖² + λ2 ‖z‖² (the weights on the internal scale,
// internal_weights) for one chunk of samples: Adam
// (latent_lr) from z ~ N(0, I) (latent_init normal) or z = 0 (zero) for up to latent_steps
// iterations, keeping each sample's best iterate by its own R + λ2 ‖z‖² (the penalty is a
// property of the chunk, not of one sample). With latent_tol > 0 the chunk stops once the mean
// of those best scores gained less than latent_tol of itself over the last kLatentWindow
// iterations.
Tensor Trainer::infer_latents(const std::vector<std::size_t>& ids, std::uint64_t seed, LatentChunk& out) {
  auto& g = net_->dec[0];
  const auto gparams = g->parameters();
  Batch b = make_batch(*src_, ids, false);
  Tensors t = to_tensors(b, src_->times(), dev_, o_);
  torch::manual_seed(seed);
  auto z = (o_.latent_init == LatentInit::kZero ? torch::zeros({t.n, o_.latent_dim}, t.v.options())
                                                : torch::randn({t.n, o_.latent_dim}, t.v.options()))
               .requires_grad_(true);
  torch::optim::Adam opt({z}, torch::optim::AdamOptions(o_.latent_lr));
  auto best = z.detach().clone();
  auto best_loss = torch::full({t.n}, std::numeric_limits<float>::infinity(), t.v.options());
  const bool mean_norm = o_.penalty_norm == PenaltyNorm::kMean;
  double window_start = std::numeric_limits<double>::infinity();
  int it = 0;
  for (;; ++it) {
    const auto pred = g->forward(t.t, z, t.v);
    const auto per = nn::risk_per_sample(pred, t.y, t.head, t.mask, o_.alpha, o_.dist_scale_m);
    {  // the iterate before this step's update
      torch::NoGradGuard ng;
      const auto score = per + w_.latent_lambda2 * z.pow(2).sum(1);
      const auto better = score < best_loss;
      best_loss = torch::where(better, score, best_loss);
      best = torch::where(better.unsqueeze(1), z.detach(), best);
    }
    if (it == o_.latent_steps) break;
    if (o_.latent_tol > 0 && it % kLatentWindow == 0) {
      const double now = best_loss.mean().item<double>();
      if (it > 0 && window_start - now < o_.latent_tol * now) break;
      window_start = now;
    }
    const auto r = nn::risk(pred, t.y, t.head, t.mask, o_.alpha, o_.dist_scale_m);
    Tensor loss = r + w_.latent_lambda2 * z.pow(2).sum(1).mean();
    if (w_.latent_lambda > 0) loss = loss + w_.latent_lambda * nn::grad_norm_penalty(r, gparams, mean_norm);
    opt.zero_grad();
    torch::autograd::backward({loss}, {}, c10::nullopt, false, {z});
    opt.step();
  }
  {
    torch::NoGradGuard ng;
    out.risk = nn::risk(g->forward(t.t, best, t.v), t.y, t.head, t.mask, o_.alpha, o_.dist_scale_m).item<double>();
  }
  out.iterations = it;
  return best;
}

namespace {

// Mean over samples of the mean point error (m) of G(t, z, v) against the futures.
double latent_ade(Net& net, const TrainOptions& o, const DataSource& src, const Tensor& z, const torch::Device& dev) {
  torch::NoGradGuard ng;
  double sum = 0;
  const std::size_t n = src.samples().size();
  for (std::size_t lo = 0; lo < n; lo += 512) {
    std::vector<std::size_t> ids;
    for (std::size_t i = lo; i < std::min(n, lo + 512); ++i) ids.push_back(i);
    Batch b = make_batch(src, ids, false);
    Tensors t = to_tensors(b, src.times(), dev, o);
    const auto pred = net->dec[0]->forward(t.t, z.index_select(0, t.sample), t.v);
    const auto err = (pred - t.y).norm(2, 2) * t.mask;  // [B, K]
    sum += (err.sum(1) / t.mask.sum(1).clamp_min(1.0)).sum().item<double>();
  }
  return n > 0 ? sum / double(n) : 0.0;
}

// The latents' cache file, under the hash of the decoder's weights and of the options that
// change the result (key: the JSON hashed, stored beside the latents).
struct LatentCache {
  std::string key;
  fs::path file;
};

LatentCache latent_cache(const TrainOptions& o, const LossWeights& w, const std::string& manifest_sha256,
                         std::size_t samples, const fs::path& run_dir) {
  const auto dec_file = run_dir / "decoder.pt";
  // The decoder's weights, not the file's bytes: libtorch writes the optimiser state in no fixed
  // order, so the bytes of equal checkpoints differ (and a resumed run would miss the cache).
  const std::string dec_hash = parameters_digest(dec_file, "dec0.");
  const nlohmann::json key_j{{"decoder_weights_sha256", dec_hash},
                             {"dataset", manifest_sha256},
                             {"latent_steps", o.latent_steps},
                             {"latent_tol", o.latent_tol},
                             {"latent_lr", o.latent_lr},
                             {"latent_init", name_of(o.latent_init)},
                             {"latent_lambda", w.latent_lambda},  // the internal weights: what the result depends on
                             {"latent_lambda2", w.latent_lambda2},
                             {"latent_batch", o.latent_batch},
                             {"penalty_norm", name_of(o.penalty_norm)},
                             {"alpha", o.alpha},
                             {"points", o.future_points},
                             {"horizon_s", o.horizon_s},
                             {"seed", o.seed},
                             {"val_fraction", o.val_fraction},
                             {"poses", o.poses},
                             {"samples", samples}};
  const std::string kd = key_j.dump();
  const std::string key = sha256_hex({reinterpret_cast<const std::uint8_t*>(kd.data()), kd.size()}).substr(0, 16);
  const auto cache = run_dir / "cache" / ("latents-" + key + ".pt");
  return {kd, cache};
}

}  // namespace

// Per environment in chunks of latent_batch, cached on disk under the hash of the decoder's
// weights and the options that change the result. Logs the gate figure: the ADE (m) of the
// decoder on the inferred latents against the training futures (metrics.jsonl, stage latents).
void Trainer::load_or_compute_latents(bool log_gate) {
  const auto [kd, cache] = latent_cache(o_, w_, meta_.manifest_sha256, src_->samples().size(), r_.run_dir);
  if (fs::exists(cache)) {
    torch::serialize::InputArchive a;
    a.load_from(cache.string());
    a.read("z", latents_);
    latents_ = latents_.to(dev_);
    c10::IValue gate;
    if (log_gate && a.try_read("gate", gate) && gate.isString()) {  // the figures of the run that inferred them
      auto j = nlohmann::ordered_json::parse(gate.toStringRef());
      j["total_step"] = total_ + 1;
      append_metrics(j);
    }
    log("latents: " + std::to_string(latents_.size(0)) + " from cache " + cache.filename().string());
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = src_->samples().size();
  auto z_all = torch::zeros({std::int64_t(n), o_.latent_dim});
  double risk_sum = 0;
  std::size_t chunks = 0, iterations = 0;
  for (const auto& pool : src_->by_env())
    for (std::size_t lo = 0; lo < pool.size(); lo += std::size_t(o_.latent_batch)) {
      const std::vector<std::size_t> ids(pool.begin() + lo, pool.begin() + std::min(pool.size(), lo + o_.latent_batch));
      LatentChunk c;
      const auto z = infer_latents(ids, mix(o_.seed ^ mix(0x1a7e47ULL + chunks)), c);
      const auto idx = torch::tensor(std::vector<std::int64_t>(ids.begin(), ids.end()), torch::kInt64);
      z_all.index_copy_(0, idx, z.to(torch::kCPU));
      risk_sum += c.risk;
      iterations += std::size_t(c.iterations);
      ++chunks;
    }
  latents_ = z_all.to(dev_);
  const double ade = latent_ade(net_, o_, *src_, latents_, dev_);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::ordered_json gate{{"stage", "latents"},
                                    {"step", 0},
                                    {"total_step", total_ + 1},
                                    {"risk", chunks ? risk_sum / double(chunks) : 0.0},
                                    {"latent_ade_m", ade},
                                    {"iterations", chunks ? double(iterations) / double(chunks) : 0.0},
                                    {"seconds", s}};
  if (comm_->rank() == 0) {
    fs::create_directories(cache.parent_path());
    torch::serialize::OutputArchive a;
    a.write("z", z_all);
    a.write("key", c10::IValue(kd));
    a.write("gate", c10::IValue(gate.dump()));
    std::ostringstream out;
    a.save_to(out);
    write_file_atomic(cache, out.str());
  }
  if (log_gate) append_metrics(gate);
  char line[200];
  std::snprintf(line, sizeof line,
                "latents: inferred %zu in %.1f s (%.0f iterations per chunk), decoder on them: ADE %.3f m (risk %.4g); "
                "cached as ",
                n, s, chunks ? double(iterations) / double(chunks) : 0.0, ade,
                chunks ? risk_sum / double(chunks) : 0.0);
  log(line + cache.filename().string());
}

}  // namespace dgkit::train::detail
