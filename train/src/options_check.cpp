// TrainOptions::check (the rule of every field) and the encoder's map size.
#include <algorithm>
#include <sstream>

#include "dgkit/core/future.hpp"
#include "dgkit/train/options.hpp"

namespace dgkit::train {

namespace {

struct InputSet {
  bool valid = false, camera = false, route = false;
};

// "none", or camera and route joined by "+", each at most once.
InputSet parse_inputs(const std::string& s) {
  InputSet in;
  if (s == "none") {
    in.valid = true;
    return in;
  }
  std::stringstream ss(s);
  std::string part;
  int parts = 0;
  while (std::getline(ss, part, '+')) {
    bool& flag = part == "camera" ? in.camera : in.route;
    if ((part != "camera" && part != "route") || flag) return {};
    flag = true;
    ++parts;
  }
  in.valid = parts > 0 && s.back() != '+';
  return in;
}

// inputs and kinematics: known values, something for the model to see, and the methods whose
// extra modules need the image (DAL's domain classifier and MixStyle act on the conv trunk's
// features, DIVA reconstructs the image).
}  // namespace

std::string input_set_rule(const std::string& s) {
  return parse_inputs(s).valid ? std::string() : "inputs = " + s + ": expected camera+route, route, camera or none";
}

namespace {

std::string inputs_rule(const TrainOptions& o) {
  if (std::string e = input_set_rule(o.inputs); !e.empty()) return e;
  if (o.inputs == "none" && o.kinematics == Kinematics::kNone)
    return "inputs = none and kinematics = none: the encoder would see nothing; give it the camera, the route map "
           "or a kinematic input";
  if (o.inputs == "none" && is_method(o.method)) {
    const MethodInfo& m = method_info(o.method);
    if (m.domain_head || m.mixstyle || m.diva)
      return "inputs = none: method " + o.method + " needs the image (" +
             (m.diva ? "it reconstructs it" : "it acts on the conv trunk's features") + ")";
  }
  return {};
}

}  // namespace

std::vector<std::string> input_choices() { return {"camera+route", "route", "camera", "none"}; }

bool TrainOptions::uses_camera() const { return parse_inputs(inputs).camera; }
bool TrainOptions::uses_route() const { return parse_inputs(inputs).route; }

std::pair<int, int> encoder_map_size(int height, int width, const std::vector<int>& kernels,
                                     const std::vector<int>& strides) {
  const std::size_t n = std::max(kernels.size(), strides.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int k = i < kernels.size() ? kernels[i] : 3, s = i < strides.size() ? strides[i] : 1;
    if (k < 1 || s < 1) return {0, 0};
    height = (height + 2 * (k / 2) - k) / s + 1;
    width = (width + 2 * (k / 2) - k) / s + 1;
    if (i + 1 < n) height /= 2, width /= 2;
    if (height < 1 || width < 1) return {0, 0};
  }
  return {height, width};
}

namespace {

std::string bad(const std::string& field, const std::string& value, const std::string& rule) {
  return field + " = " + value + ": " + rule;
}

// The method, the image size, the route maps and their jitter.
std::string data_rule(const TrainOptions& o) {
  if (!is_method(o.method)) return bad("method", o.method, "not a dgtrain method");
  if (o.image_width < 8 || o.image_height < 8)
    return bad("image_width x image_height", std::to_string(o.image_width) + "x" + std::to_string(o.image_height),
               "must be at least 8x8");
  if (o.routemaps == "live" && o.map.empty()) return bad("routemaps", "live", "needs a map file (--map FILE)");
  if (o.routemaps != "live" && !o.map.empty())
    return bad("map", o.map[0], "only with routemaps = live (--routemaps live)");
  for (const auto& m : o.map)
    if (m.empty()) return bad("map", "\"\"", "an empty file name");
  if (o.map_cache.empty()) return bad("map_cache", "\"\"", "expected none, auto or a cache file");
  if (o.map.size() > 1 && o.map_cache != "none" && o.map_cache != "auto")
    return bad("map_cache", o.map_cache, "one cache file for " + std::to_string(o.map.size()) + " maps; use auto");
  if (o.route != "none" && o.route != "gt-future" && o.route != "graph" && o.route != "snapped")
    return bad("route", o.route, "expected none, gt-future, graph or snapped");
  if (!(o.jitter_heading_deg >= 0 && o.jitter_heading_deg <= 180))
    return bad("jitter_heading_deg", std::to_string(o.jitter_heading_deg), "must be in [0, 180]");
  if (!(o.jitter_offset_m >= 0 && o.jitter_offset_m <= 100))
    return bad("jitter_offset_m", std::to_string(o.jitter_offset_m), "must be in [0, 100]");
  return {};
}

// The encoder's blocks (channels, kernels, strides) and what they leave of the image.
std::string encoder_rule(const TrainOptions& o) {
  if (o.encoder_channels.empty()) return bad("encoder_channels", "[]", "needs at least one block");
  for (int c : o.encoder_channels)
    if (c < 1) return bad("encoder_channels", std::to_string(c), "each must be >= 1");
  if (o.encoder_kernels.size() > o.encoder_channels.size() || o.encoder_strides.size() > o.encoder_channels.size())
    return bad("encoder_kernels / encoder_strides",
               std::to_string(o.encoder_kernels.size()) + " / " + std::to_string(o.encoder_strides.size()),
               "at most one per block of encoder_channels");
  for (int k : o.encoder_kernels)
    if (k < 1 || k > 15) return bad("encoder_kernels", std::to_string(k), "each must be in 1..15");
  for (int st : o.encoder_strides)
    if (st < 1 || st > 8) return bad("encoder_strides", std::to_string(st), "each must be in 1..8");
  {
    std::vector<int> k = o.encoder_kernels, st = o.encoder_strides;
    k.resize(o.encoder_channels.size(), 3);
    st.resize(o.encoder_channels.size(), 1);
    if (encoder_map_size(o.image_height, o.image_width, k, st).first < 1)
      return bad("encoder_channels", std::to_string(o.encoder_channels.size()) + " blocks",
                 "the strides and 2x poolings shrink a " + std::to_string(o.image_width) + "x" +
                     std::to_string(o.image_height) + " image to nothing");
  }
  return {};
}

// What a sample gives the model: mirroring, inputs, kinematics, acceleration.
std::string sample_rule(const TrainOptions& o) {
  if (!(o.mirror >= 0 && o.mirror <= 1)) return bad("mirror", std::to_string(o.mirror), "must be in [0, 1]");
  if (std::string e = inputs_rule(o); !e.empty()) return e;
  if (o.kinematics == Kinematics::kHistory)
    if (std::string e = history_rule(o.history_s, o.history_points); !e.empty()) return e;
  if (std::string e = accel_window_rule(o.accel_window_s); !e.empty())
    return bad("accel_window_s", std::to_string(o.accel_window_s), e);
  if (!(o.accel_scale_mps2 > 0)) return bad("accel_scale_mps2", std::to_string(o.accel_scale_mps2), "must be > 0");
  return {};
}

// The decoder, the losses and their optimisers' choices, validation, the future predicted.
std::string objective_rule(const TrainOptions& o) {
  if (!(o.weight_decay >= 0)) return bad("weight_decay", std::to_string(o.weight_decay), "must be >= 0");
  if (o.loss_scale != "metres")
    return bad("loss_scale", o.loss_scale, "expected metres (options files may say dist_scale: converted when read)");
  if (!(o.gan_clip >= 0) || !(o.gan_start_weight >= 0) || !(o.gan_speed_weight >= 0))
    return "gan_clip, gan_start_weight and gan_speed_weight must be >= 0";
  if (!(o.gan_mirror >= 0 && o.gan_mirror <= 1))
    return bad("gan_mirror", std::to_string(o.gan_mirror), "must be in [0, 1]");
  if (!(o.latent_lambda >= 0) || !(o.lambda_start >= 0)) return "latent_lambda and lambda_start must be >= 0";
  if (!(o.val_fraction >= 0 && o.val_fraction < 1))
    return bad("val_fraction", std::to_string(o.val_fraction), "must be in [0, 1)");
  if (o.val_every < 0) return bad("val_every", std::to_string(o.val_every), "must be >= 0");
  if (o.future_points < 1) return bad("future_points", std::to_string(o.future_points), "must be >= 1");
  if (!(o.horizon_s > 0)) return bad("horizon_s", std::to_string(o.horizon_s), "must be > 0");
  return {};
}

// Sizes, steps, rates and weights of every method, threads, device, checkpoints, scales.
std::string run_rule(const TrainOptions& o) {
  if (o.latent_dim < 1 || o.decoder_width < 2 || o.critic_width < 1 || o.encoder_fc < 1)
    return "latent_dim, decoder_width (>= 2), critic_width and encoder_fc must be positive";
  if (o.batch < 1) return bad("batch", std::to_string(o.batch), "must be >= 1");
  if (o.steps < 0) return bad("steps", std::to_string(o.steps), "must be >= 0");
  if (o.n_critic < 1) return bad("n_critic", std::to_string(o.n_critic), "must be >= 1");
  if (!(o.lr > 0) || !(o.gan_lr > 0) || !(o.latent_lr > 0)) return "lr, gan_lr and latent_lr must be > 0";
  if (o.lambda < 0 || o.alpha < 0 || o.gp_weight < 0 || o.latent_lambda2 < 0 || o.dal_weight < 0)
    return "lambda, alpha, gp_weight, latent_lambda2 and dal_weight must be >= 0";
  if (o.lambda_warmup < 0) return bad("lambda_warmup", std::to_string(o.lambda_warmup), "must be >= 0");
  if (o.latent_steps < 1 || o.latent_batch < 1) return "latent_steps and latent_batch must be >= 1";
  if (!(o.latent_tol >= 0 && o.latent_tol < 1))
    return bad("latent_tol", std::to_string(o.latent_tol), "must be in [0, 1)");
  if (o.mixstyle_p < 0 || o.mixstyle_p > 1) return bad("mixstyle_p", std::to_string(o.mixstyle_p), "must be in [0, 1]");
  if (!(o.mixstyle_alpha > 0)) return bad("mixstyle_alpha", std::to_string(o.mixstyle_alpha), "must be > 0");
  if (o.diva_zd_dim < 1 || o.diva_zx_dim < 1) return "diva_zd_dim and diva_zx_dim must be >= 1";
  if (o.diva_beta < 0 || o.diva_alpha_d < 0 || o.diva_alpha_y < 0 || o.diva_beta_warmup < 0)
    return "diva_beta, diva_alpha_d, diva_alpha_y and diva_beta_warmup must be >= 0";
  if (!(o.diva_recon_sigma > 0)) return bad("diva_recon_sigma", std::to_string(o.diva_recon_sigma), "must be > 0");
  if (o.diva_recon_downsample < 1 || o.image_height / o.diva_recon_downsample < 1 ||
      o.image_width / o.diva_recon_downsample < 1)
    return bad("diva_recon_downsample", std::to_string(o.diva_recon_downsample),
               "must be >= 1 and leave at least 1x1 pixels");
  if (o.rip_k < 1 || o.rip_steps < 0) return "rip_k must be >= 1 and rip_steps >= 0";
  if (o.threads < 0) return bad("threads", std::to_string(o.threads), "must be >= 0 (0 = all cores)");
  if (o.loader_threads < 1) return bad("loader_threads", std::to_string(o.loader_threads), "must be >= 1");
  if (o.checkpoint_every < 1) return bad("checkpoint_every", std::to_string(o.checkpoint_every), "must be >= 1");
  if (!(o.time_scale_s > 0) || !(o.dist_scale_m > 0) || !(o.speed_scale_mps > 0))
    return "time_scale_s, dist_scale_m and speed_scale_mps must be > 0";
  return {};
}

}  // namespace

// The rules in order: the first broken one is the message.
std::string TrainOptions::check() const {
  for (const auto rule : {data_rule, encoder_rule, sample_rule, objective_rule, run_rule})
    if (std::string e = rule(*this); !e.empty()) return e;
  return {};
}

}  // namespace dgkit::train
