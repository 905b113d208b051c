// TrainOptions::check (the rule of every field: the ranges in one table, the rules that
// involve several fields after it) and the encoder's map size.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "dgkit/core/future.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/train/options.hpp"
#include "fields.hpp"

namespace dgkit::train {

namespace {

// inputs and kinematics: something for the model to see, and the methods whose extra modules
// need the image (DAL's domain classifier and MixStyle act on the conv trunk's features, DIVA
// reconstructs the image).
std::string inputs_rule(const TrainOptions& o) {
  if (o.inputs == Inputs::kNone && o.kinematics == Kinematics::kNone)
    return "inputs = none and kinematics = none: the encoder would see nothing; give it the camera, the route map "
           "or a kinematic input";
  if (o.inputs == Inputs::kNone && is_method(o.method)) {
    const MethodInfo& m = method_info(o.method);
    if (m.domain_head || m.mixstyle || m.diva)
      return "inputs = none: method " + o.method + " needs the image (" +
             (m.diva ? "it reconstructs it" : "it acts on the conv trunk's features") + ")";
  }
  return {};
}

}  // namespace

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

// The allowed values of one numeric field: [lo, hi], either end open (an infinite end is open).
struct Range {
  std::string_view field;
  double lo, hi;
  bool lo_open = false, hi_open = false;
  std::string_view note = {};  // what a special value means, after the rule
};
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr bool kOpen = true;

// Every field whose rule is a range alone, once; check() tests them in this order. The fields
// whose rule involves another field (the image and encoder sizes, the history, the inputs) have
// their own rules below.
constexpr Range kRanges[] = {
    {"jitter_heading_deg", 0, 180},
    {"jitter_offset_m", 0, 100},
    {"future_points", 1, kInf},
    {"horizon_s", 0, kInf, kOpen},
    {"loader_threads", 1, kInf},
    {"mirror", 0, 1},
    {"accel_scale_mps2", 0, kInf, kOpen},
    {"val_fraction", 0, 1, false, kOpen},
    {"val_every", 0, kInf, false, false, "0 = at each stage's end only"},
    {"encoder_fc", 1, kInf},
    {"latent_dim", 1, kInf},
    {"decoder_width", 2, kInf},
    {"critic_width", 1, kInf},
    {"time_scale_s", 0, kInf, kOpen},
    {"dist_scale_m", 0, kInf, kOpen},
    {"speed_scale_mps", 0, kInf, kOpen},
    {"batch", 1, kInf},
    {"lr", 0, kInf, kOpen},
    {"weight_decay", 0, kInf},
    {"steps", 0, kInf},
    {"gan_steps", -1, kInf, false, false, "-1 = steps"},
    {"pretrain_steps", -1, kInf, false, false, "-1 = steps"},
    {"n_critic", 1, kInf},
    {"gan_lr", 0, kInf, kOpen},
    {"gan_clip", 0, kInf, false, false, "0 = off"},
    {"gp_weight", 0, kInf},
    {"gan_start_weight", 0, kInf},
    {"gan_speed_weight", 0, kInf},
    {"gan_mirror", 0, 1},
    {"max_speed_mps", 0, kInf, false, false, "0 = the largest speed in the training data"},
    {"latent_steps", 1, kInf},
    {"latent_tol", 0, 1, false, kOpen},
    {"latent_lr", 0, kInf, kOpen},
    {"latent_lambda", 0, kInf},
    {"latent_lambda2", 0, kInf},
    {"latent_batch", 1, kInf},
    {"alpha", 0, kInf},
    {"lambda", 0, kInf},
    {"lambda_start", 0, kInf},
    {"lambda_warmup", 0, kInf},
    {"mixstyle_p", 0, 1},
    {"mixstyle_alpha", 0, kInf, kOpen},
    {"dal_weight", 0, kInf},
    {"diva_zd_dim", 1, kInf},
    {"diva_zx_dim", 1, kInf},
    {"diva_beta", 0, kInf},
    {"diva_beta_warmup", 0, kInf},
    {"diva_alpha_d", 0, kInf},
    {"diva_alpha_y", 0, kInf},
    {"diva_recon_sigma", 0, kInf, kOpen},
    {"rip_k", 1, kInf},
    {"rip_steps", 0, kInf},
    {"rip_lr", 0, kInf, kOpen},
    {"threads", 0, kInf, false, false, "0 = all cores"},
    {"checkpoint_every", 1, kInf},
};

// A numeric field's value as the rules read it.
struct Number {
  double value = 0;
  bool integral = false;
};
template <class T>
std::optional<Number> number(const T& v) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
    return Number{static_cast<double>(v), std::is_integral_v<T>};
  else
    return std::nullopt;
}
// The value of the field named `field`, found through the one field list; a name in kRanges
// that is no numeric field is a mistake in this file (std::logic_error, which every check()
// of the suite would raise).
Number number_of(const TrainOptions& o, std::string_view field) {
#define X(f)       \
  if (field == #f) \
    if (auto n = number(o.f)) return *n;
  DGKIT_TRAIN_FIELDS(X)
#undef X
  throw std::logic_error("options_check.cpp: kRanges names '" + std::string(field) + "', no numeric field");
}

// "must be in [0, 1)", "must be >= 1", "must be > 0", with the note in parentheses.
std::string range_text(const Range& r) {
  std::string s;
  if (r.hi == kInf)
    s = std::string(r.lo_open ? "must be > " : "must be >= ") + text::format_double(r.lo);
  else
    s = "must be in " + std::string(r.lo_open ? "(" : "[") + text::format_double(r.lo) + ", " +
        text::format_double(r.hi) + (r.hi_open ? ")" : "]");
  if (!r.note.empty()) s += " (" + std::string(r.note) + ")";
  return s;
}

std::string range_rule(const TrainOptions& o) {
  for (const Range& r : kRanges) {
    const Number n = number_of(o, r.field);
    const double v = n.value;
    const bool ok = (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open || r.hi == kInf ? v < r.hi : v <= r.hi);
    if (!ok) {
      const std::string value = n.integral ? std::to_string(static_cast<std::int64_t>(v)) : text::format_double(v);
      return bad(std::string(r.field), value, range_text(r));
    }
  }
  return {};
}

// The method, the image size, the route maps.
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

// What a sample gives the model: inputs, kinematics, the history and acceleration windows.
std::string sample_rule(const TrainOptions& o) {
  if (std::string e = inputs_rule(o); !e.empty()) return e;
  if (o.kinematics == Kinematics::kHistory)
    if (std::string e = history_rule(o.history_s, o.history_points); !e.empty()) return e;
  if (std::string e = accel_window_rule(o.accel_window_s); !e.empty())
    return bad("accel_window_s", text::format_double(o.accel_window_s), e);
  return {};
}

// The scale options are held on, and DIVA's reconstruction size.
std::string objective_rule(const TrainOptions& o) {
  if (o.loss_scale != LossScale::kMetres)
    return bad("loss_scale", name_of(o.loss_scale),
               "expected metres (options files may say dist_scale: converted when read)");
  if (o.diva_recon_downsample < 1 || o.image_height / o.diva_recon_downsample < 1 ||
      o.image_width / o.diva_recon_downsample < 1)
    return bad("diva_recon_downsample", std::to_string(o.diva_recon_downsample),
               "must be >= 1 and leave at least 1x1 pixels");
  return {};
}

}  // namespace

// The rules in order: the first broken one is the message.
std::string TrainOptions::check() const {
  for (const auto rule : {data_rule, range_rule, encoder_rule, sample_rule, objective_rule})
    if (std::string e = rule(*this); !e.empty()) return e;
  return {};
}

}  // namespace dgkit::train
