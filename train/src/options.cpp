#include "dgkit/train/options.hpp"

#include <algorithm>
#include <limits>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"

namespace dgkit::train {

namespace {

// Every field once: JSON serialisation and parsing are generated from this list.
#define DGKIT_TRAIN_FIELDS(X)                                                                  \
  X(method) X(preset) X(image_width) X(image_height) X(routemaps) X(poses) X(future_points) X(horizon_s) \
  X(max_gap_s) X(loader_threads) X(cache_images) X(encoder_channels) X(encoder_fc)              \
  X(latent_dim) X(decoder_width) X(critic_width) X(norm) X(time_scale_s) X(dist_scale_m)        \
  X(speed_scale_mps) X(batch) X(lr) X(steps) X(gan_steps) X(pretrain_steps) X(n_critic)         \
  X(gan_lr) X(gp_weight) X(max_speed_mps) X(latent_steps) X(latent_lr) X(latent_lambda2)        \
  X(latent_batch) X(alpha) X(lambda) X(lambda_warmup) X(mixstyle_p) X(mixstyle_alpha)           \
  X(dal_weight) X(diva_zd_dim) X(diva_zx_dim) X(diva_beta) X(diva_beta_warmup) X(diva_alpha_d)   \
  X(diva_alpha_y) X(diva_recon_sigma) X(diva_recon_downsample) X(rip_k) X(rip_steps) X(rip_lr)  \
  X(seed) X(threads) X(device)                                                                 \
  X(checkpoint_every)

const std::vector<MethodInfo> kMethods = {
    {"ours", "three stages: WGAN-GP decoder, inferred latents + encoder pre-training, NIRM "
             "fine-tuning with the decoder frozen"},
    {"e2e-nt", "encoder and neural-trajectory decoder end to end, risk only (ERM)"},
    {"e2e-nt-nirm", "end to end with the NIRM penalty"},
    {"random-nt-nirm", "frozen randomly initialised decoder, encoder trained with NIRM"},
    {"traj-irm", "IRMv1 on the 16 discrete points with a fixed scalar dummy classifier"},
    {"latent-irmv1", "stages 1-2 of ours, then IRMv1 regression of the inferred latents"},
    {"mixstyle", "e2e-nt with MixStyle in the CNN trunk (p, alpha)"},
    {"dal", "e2e-nt with a domain classifier on the features through gradient reversal"},
    {"diva", "three latent subspaces (domain, residual, trajectory) in a VAE with learned "
             "conditional priors and auxiliary domain/trajectory heads"},
    {"rip", "ensemble of K e2e-nt models, worst-case plan optimised online at prediction"},
};

}  // namespace

const std::vector<MethodInfo>& methods() { return kMethods; }

bool is_method(const std::string& name) {
  return std::any_of(kMethods.begin(), kMethods.end(),
                     [&](const MethodInfo& m) { return name == m.name; });
}

std::vector<std::string> preset_names() { return {"cpu-small", "paper"}; }

TrainOptions preset(const std::string& name) {
  TrainOptions o;  // in-class defaults are cpu-small
  if (name == "cpu-small") return o;
  if (name == "paper") {
    o.preset = "paper";
    o.image_width = 400;
    o.image_height = 200;
    o.encoder_channels = {64, 128, 256, 64};
    o.encoder_fc = 256;
    o.decoder_width = 512;
    o.critic_width = 512;
    o.batch = 32;
    o.lr = 3e-4;
    o.steps = 50000;
    o.gan_steps = 20000;
    o.pretrain_steps = 20000;
    o.latent_steps = 100;
    o.latent_batch = 256;
    o.lambda_warmup = 1000;
    o.checkpoint_every = 1000;
    return o;
  }
  throw UsageError("--preset: unknown preset '" + name + "' (known: cpu-small, paper)");
}

std::string TrainOptions::check() const {
  const auto bad = [](const std::string& field, const std::string& value, const std::string& rule) {
    return field + " = " + value + ": " + rule;
  };
  if (!is_method(method)) return bad("method", method, "not a dgtrain method");
  if (image_width < 8 || image_height < 8)
    return bad("image_width x image_height", std::to_string(image_width) + "x" +
               std::to_string(image_height), "must be at least 8x8");
  if (encoder_channels.empty()) return bad("encoder_channels", "[]", "needs at least one block");
  for (int c : encoder_channels)
    if (c < 1) return bad("encoder_channels", std::to_string(c), "each must be >= 1");
  const int shrink = 1 << encoder_channels.size();
  if (image_width < shrink || image_height < shrink)
    return bad("encoder_channels", std::to_string(encoder_channels.size()) + " blocks",
               "too many 2x poolings for the image size");
  if (norm != "batch" && norm != "group" && norm != "none")
    return bad("norm", norm, "expected batch, group or none");
  if (future_points < 1) return bad("future_points", std::to_string(future_points), "must be >= 1");
  if (!(horizon_s > 0)) return bad("horizon_s", std::to_string(horizon_s), "must be > 0");
  if (latent_dim < 1 || decoder_width < 2 || critic_width < 1 || encoder_fc < 1)
    return "latent_dim, decoder_width (>= 2), critic_width and encoder_fc must be positive";
  if (batch < 1) return bad("batch", std::to_string(batch), "must be >= 1");
  if (steps < 0) return bad("steps", std::to_string(steps), "must be >= 0");
  if (n_critic < 1) return bad("n_critic", std::to_string(n_critic), "must be >= 1");
  if (!(lr > 0) || !(gan_lr > 0) || !(latent_lr > 0))
    return "lr, gan_lr and latent_lr must be > 0";
  if (lambda < 0 || alpha < 0 || gp_weight < 0 || latent_lambda2 < 0 || dal_weight < 0)
    return "lambda, alpha, gp_weight, latent_lambda2 and dal_weight must be >= 0";
  if (lambda_warmup < 0) return bad("lambda_warmup", std::to_string(lambda_warmup), "must be >= 0");
  if (latent_steps < 1 || latent_batch < 1) return "latent_steps and latent_batch must be >= 1";
  if (mixstyle_p < 0 || mixstyle_p > 1) return bad("mixstyle_p", std::to_string(mixstyle_p), "must be in [0, 1]");
  if (!(mixstyle_alpha > 0)) return bad("mixstyle_alpha", std::to_string(mixstyle_alpha), "must be > 0");
  if (diva_zd_dim < 1 || diva_zx_dim < 1) return "diva_zd_dim and diva_zx_dim must be >= 1";
  if (diva_beta < 0 || diva_alpha_d < 0 || diva_alpha_y < 0 || diva_beta_warmup < 0)
    return "diva_beta, diva_alpha_d, diva_alpha_y and diva_beta_warmup must be >= 0";
  if (!(diva_recon_sigma > 0)) return bad("diva_recon_sigma", std::to_string(diva_recon_sigma), "must be > 0");
  if (diva_recon_downsample < 1 || image_height / diva_recon_downsample < 1 || image_width / diva_recon_downsample < 1)
    return bad("diva_recon_downsample", std::to_string(diva_recon_downsample), "must be >= 1 and leave at least 1x1 pixels");
  if (rip_k < 1 || rip_steps < 0) return "rip_k must be >= 1 and rip_steps >= 0";
  if (threads < 0) return bad("threads", std::to_string(threads), "must be >= 0 (0 = all cores)");
  if (loader_threads < 1) return bad("loader_threads", std::to_string(loader_threads), "must be >= 1");
  if (device != "cpu" && device != "cuda") return bad("device", device, "expected cpu or cuda");
  if (checkpoint_every < 1) return bad("checkpoint_every", std::to_string(checkpoint_every), "must be >= 1");
  if (!(time_scale_s > 0) || !(dist_scale_m > 0) || !(speed_scale_mps > 0))
    return "time_scale_s, dist_scale_m and speed_scale_mps must be > 0";
  return {};
}

nlohmann::json to_json(const TrainOptions& o) {
  nlohmann::ordered_json j;
#define X(f) j[#f] = o.f;
  DGKIT_TRAIN_FIELDS(X)
#undef X
  return nlohmann::json::parse(j.dump());  // plain json (sorted keys) for hashing stability
}

std::string to_json_text(const TrainOptions& o) {
  nlohmann::ordered_json j;
#define X(f) j[#f] = o.f;
  DGKIT_TRAIN_FIELDS(X)
#undef X
  return j.dump(2);
}

namespace {

// Converts v to T if it has T's JSON type and fits (nlohmann's get<int>() of 1e300 or of 2.5
// would convert silently, the former with undefined behaviour).
template <class T>
bool get_checked(const nlohmann::json& v, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) return false;
    out = v.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) return false;
      out = static_cast<T>(u);
    } else if (v.is_number_integer()) {
      const auto i = v.get<std::int64_t>();
      if constexpr (std::is_unsigned_v<T>) {
        if (i < 0 || static_cast<std::uint64_t>(i) > std::numeric_limits<T>::max()) return false;
      } else {
        if (i < std::numeric_limits<T>::min() || i > std::numeric_limits<T>::max()) return false;
      }
      out = static_cast<T>(i);
    } else {
      return false;
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) return false;
    out = v.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) return false;
    out = v.get<std::string>();
  } else {  // std::vector of one of the above
    if (!v.is_array()) return false;
    T tmp;
    for (const auto& e : v) {
      typename T::value_type x{};
      if (!get_checked(e, x)) return false;
      tmp.push_back(x);
    }
    out = std::move(tmp);
  }
  return true;
}

}  // namespace

void apply_json(TrainOptions& o, const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw UsageError(source + ": expected a JSON object of options");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    bool known = false;
    bool ok = true;
#define X(f)                                                \
  if (key == #f) {                                          \
    known = true;                                           \
    ok = get_checked(it.value(), o.f);                      \
  }
    DGKIT_TRAIN_FIELDS(X)
#undef X
    if (!ok)
      throw UsageError(source + ": option '" + key + "': wrong type or out of range (" +
                       it.value().dump() + ")");
    if (!known) throw UsageError(source + ": unknown option '" + key + "'");
  }
}

}  // namespace dgkit::train
