#include "dgkit/train/options.hpp"

#include <algorithm>
#include <limits>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/future.hpp"
#include "fields.hpp"

namespace dgkit::train {

namespace {

const StageInfo kGan{"gan", StepKind::kGan};
const StageInfo kLat{"latents", StepKind::kLatents};
const StageInfo kTrain{"train", StepKind::kRegress};

const std::vector<MethodInfo> kMethods = {
    {.name = "ours",
     .summary = "three stages: WGAN-GP decoder, inferred latents + encoder pre-training, NIRM "
                "fine-tuning with the decoder frozen",
     .stages = {kGan, kLat, {"pretrain", StepKind::kPretrain}, {"finetune", StepKind::kRegress, true, false}},
     .critic = true},
    {.name = "e2e-nt",
     .summary = "encoder and neural-trajectory decoder end to end, risk only (ERM)",
     .stages = {kTrain}},
    {.name = "e2e-nt-nirm",
     .summary = "end to end with the NIRM penalty",
     .stages = {{"train", StepKind::kRegress, true, true}}},
    {.name = "random-nt-nirm",
     .summary = "frozen randomly initialised decoder, encoder trained with NIRM",
     .stages = {{"train", StepKind::kRegress, true, false}}},
    {.name = "traj-irm",
     .summary = "IRMv1 on the 16 discrete points with a fixed scalar dummy classifier",
     .stages = {{"train", StepKind::kTrajIrm}},
     .points_head = true},
    {.name = "latent-irmv1",
     .summary = "stages 1-2 of ours, then IRMv1 regression of the inferred latents",
     .stages = {kGan, kLat, {"train", StepKind::kLatentIrm}},
     .critic = true},
    {.name = "mixstyle",
     .summary = "e2e-nt with MixStyle in the CNN trunk (p, alpha)",
     .stages = {kTrain},
     .mixstyle = true},
    {.name = "dal",
     .summary = "e2e-nt with a domain classifier on the features through gradient reversal",
     .stages = {kTrain},
     .domain_head = true,
     .needs_envs = true},
    {.name = "diva",
     .summary = "three latent subspaces (domain, residual, trajectory) in a VAE with learned "
                "conditional priors and auxiliary domain/trajectory heads",
     .stages = {{"train", StepKind::kDiva}},
     .diva = true,
     .needs_envs = true},
    {.name = "rip",
     .summary = "ensemble of K e2e-nt models, worst-case plan optimised online at prediction",
     .stages = {{"member", StepKind::kRegress}},
     .ensemble = true},
};

}  // namespace

const std::vector<MethodInfo>& methods() { return kMethods; }

bool is_method(const std::string& name) {
  return std::any_of(kMethods.begin(), kMethods.end(), [&](const MethodInfo& m) { return name == m.name; });
}

const MethodInfo& method_info(const std::string& name) {
  for (const auto& m : kMethods)
    if (name == m.name) return m;
  throw UsageError("unknown method '" + name + "'");
}

namespace {

// The paper's network and schedules (Wang et al. 2022 and the authors' DG-TrajGen scripts);
// docs/dgtrain.md lists where the values come from and the deliberate deviations.
TrainOptions paper_preset() {
  TrainOptions o;
  o.preset = "paper";
  o.image_width = 400;
  o.image_height = 200;
  o.encoder_channels = {64, 128, 256, 64};
  o.encoder_kernels = {5, 5, 3, 3};
  o.encoder_strides = {3, 4, 2, 2};
  o.encoder_fc = 256;
  o.decoder_width = 512;
  o.critic_width = 512;
  o.batch = 32;
  o.lr = 3e-4;            // the paper's text (the scripts use 1e-5 in stages 2 and 3)
  o.weight_decay = 5e-4;  // the scripts' Adam/RMSprop weight decay (m², as every weight here)
  o.steps = 50000;
  o.gan_steps = 20000;
  o.pretrain_steps = 20000;
  o.n_critic = 1;  // stage1_train_GAN.py: one critic and one generator update per batch
  o.gan_lr = 1e-4;
  o.gan_optimizer = GanOptimizer::kRmsprop;
  o.gan_clip = 1.0;       // clip_grad_value_(…, 1) on both networks
  o.latent_steps = 3000;  // get_latent: 3000 Adam steps from N(0, I), best kept
  o.latent_batch = 256;
  o.latent_lambda = 0.1;    // get_latent's penalty weight
  o.latent_lambda2 = 0.01;  // the scripts' 0.01‖z‖, here on ‖z‖²
  o.lambda_start = 0.1;     // min(10, 0.1 + step/1000)
  o.lambda = 10.0;
  o.lambda_warmup = 9900;
  o.penalty_norm = PenaltyNorm::kMean;
  o.checkpoint_every = 1000;
  return o;
}

// Sized for 2 CPU cores (docs/dgtrain.md#the-cpu-recipe): the paper's design (strided trunk,
// flattened map, the same stages) at 128×64, with the recipe chosen on training-domain
// validation runs.
TrainOptions cpu_preset() {
  TrainOptions o;
  o.preset = "cpu";
  o.image_width = 64;
  o.image_height = 32;
  o.encoder_channels = {16, 32, 32, 16};
  o.encoder_kernels = {5, 5, 3, 3};
  o.encoder_strides = {2, 2, 1, 1};  // a 2×1×16 map, flattened
  o.encoder_fc = 64;
  o.decoder_width = 256;
  o.critic_width = 256;
  o.batch = 48;
  o.lr = 1e-3;
  o.lr_schedule = LrSchedule::kCosine;
  o.weight_decay = 0.625;  // (1e-3 on the risk / 25²) the camera image is memorised without it
  // G learns the deviation from constant acceleration, and the encoder sees the last second of
  // speeds and heading changes: together 0.84-1.00 m on the validation runs against 1.12-1.15
  // with the speed alone or the acceleration (docs/experiment.md).
  o.decoder_base = DecoderBase::kCa;
  o.kinematics = Kinematics::kHistory;
  // The authors' turn balancing: E2E NT 0.852 m (sd 0.011) over 3 seeds on the validation runs,
  // against 0.905 (sd 0.085) without it (docs/experiment.md, 2026-12-22).
  o.turn_balance = true;
  // Group norm, not the paper's batch norm: the same in training and in eval mode. Over seeds 1-3
  // on the validation runs Ours 0.862 m against 0.892 and E2E NT 0.850 against 0.877, every
  // seed of both lower (docs/experiment.md, 2026-12-22, evening).
  o.norm = Norm::kGroup;
  o.mirror = 0.5;
  o.steps = 3000;
  o.gan_steps = 2000;
  o.pretrain_steps = 1000;
  o.n_critic = 1;
  o.latent_steps = 300;
  o.latent_batch = 512;
  // On the authors' scale (m²) the weights chosen on the risk / 25² (latent_lambda 0.1 = 1.6e-4,
  // latent_lambda2 1e-5, λ 0.01 -> 0.1, weight decay 1e-3 there): the same training, bit for bit.
  o.latent_lambda2 = 6.25e-3;
  o.lambda_start = 1.6e-5;
  // λ picked by leave-one-environment-out over {0, 0.1, 1, 10} (dgtrain ours --select loeo on the
  // experiment's training runs: mean ADE 1.039, 1.006, 0.984, 1.009 m; docs/experiment.md); it
  // was 1.6e-4, chosen only so that the penalty stayed below the risk.
  o.lambda = 1.0;
  o.lambda_warmup = 1000;
  o.checkpoint_every = 1000;
  return o;
}

}  // namespace

namespace {

struct PresetRow {
  PresetInfo info;
  TrainOptions (*make)();
};
// Every preset, in --help order: cpu-small is the in-class defaults.
const PresetRow kPresets[] = {
    {{kDefaultPreset, "tests, seconds"}, [] { return TrainOptions{}; }},
    {{"cpu", "2 cores, minutes"}, cpu_preset},
    {{"paper", "the published network"}, paper_preset},
};

}  // namespace

std::vector<PresetInfo> presets() {
  std::vector<PresetInfo> out;
  for (const auto& p : kPresets) out.push_back(p.info);
  return out;
}

TrainOptions preset(const std::string& name, const std::string& label) {
  for (const auto& p : kPresets)
    if (name == p.info.name) return p.make();
  std::string known;
  for (const auto& p : kPresets) known += (known.empty() ? "" : ", ") + std::string(p.info.name);
  throw UsageError(label + ": unknown preset '" + name + "' (known: " + known + ")");
}

namespace {

// A field as JSON holds it: an option enum by its name, anything else as it is.
template <class T>
auto json_value(const T& v) {
  if constexpr (std::is_enum_v<T>)
    return name_of(v);
  else
    return v;
}

}  // namespace

nlohmann::json to_json(const TrainOptions& o) {
  nlohmann::ordered_json j;
#define X(f) j[#f] = json_value(o.f);
  DGKIT_TRAIN_FIELDS(X)
#undef X
  return nlohmann::json::parse(j.dump());  // plain json (sorted keys) for hashing stability
}

std::string to_json_text(const TrainOptions& o) {
  nlohmann::ordered_json j;
#define X(f) j[#f] = json_value(o.f);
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
  } else if constexpr (std::is_enum_v<T>) {
    return v.is_string() && names_of(out).parse(v.get<std::string>(), out);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) return false;
    out = v.get<std::string>();
  } else {  // std::vector of one of the above
    if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      if (v.is_string()) {  // a list of one (options written before lists); "" = none
        out.clear();
        if (!v.get<std::string>().empty()) out.push_back(v.get<std::string>());
        return true;
      }
    }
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

namespace {

// "key = value: expected a, b or c" for a value an option enum has no name for ("" otherwise).
template <class T>
std::string enum_rule(const std::string& key, const nlohmann::json& v, const T& field) {
  if constexpr (std::is_enum_v<T>) {
    return key + " = " + (v.is_string() ? v.get<std::string>() : v.dump()) + ": expected " + names_of(field).choices();
  } else {
    (void)key, (void)v, (void)field;
    return {};
  }
}

// Each key of j over its field (the values as written).
void apply_fields(TrainOptions& o, const nlohmann::json& j, const std::string& source) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    bool known = false;
    bool ok = true;
#define X(f)                                                    \
  if (key == #f) {                                              \
    known = true;                                               \
    ok = get_checked(it.value(), o.f);                          \
    if (!ok) throw_if_invalid(enum_rule(key, it.value(), o.f)); \
  }
    DGKIT_TRAIN_FIELDS(X)
#undef X
    if (!ok)
      throw UsageError(source + ": option '" + key + "': wrong type or out of range (" + it.value().dump() + ")");
    if (!known) throw UsageError(source + ": unknown option '" + key + "'");
  }
}

// The (m²) weights given in j, written on the risk in units of dist_scale_m² (dgkit before
// loss_scale), restated in metres²: the inverse of internal_weights.
void from_dist_scale(TrainOptions& o, const nlohmann::json& j) {
  const double s2 = o.dist_scale_m * o.dist_scale_m;
  if (j.contains("lambda")) o.lambda /= s2;
  if (j.contains("lambda_start")) o.lambda_start /= s2;
  if (j.contains("latent_lambda")) o.latent_lambda /= s2;
  if (j.contains("latent_lambda2")) o.latent_lambda2 *= s2;
  if (j.contains("weight_decay")) o.weight_decay *= s2;
}

}  // namespace

LossWeights internal_weights(const TrainOptions& o) {
  const double s2 = o.dist_scale_m * o.dist_scale_m;
  return {o.lambda * s2, o.lambda_start * s2, o.latent_lambda * s2, o.latent_lambda2 / s2, o.weight_decay / s2};
}

const std::vector<std::string>& field_names() {
  static const std::vector<std::string> names = {
#define X(f) #f,
      DGKIT_TRAIN_FIELDS(X)
#undef X
  };
  return names;
}

void apply_json(TrainOptions& o, const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw UsageError(source + ": expected a JSON object of options");
  apply_fields(o, j, source);
  // Every dump of the options (config.json, checkpoints) holds method and preset: without
  // loss_scale it was written before the field, on the old scale.
  const bool old =
      j.contains("loss_scale") ? o.loss_scale == LossScale::kDistScale : j.contains("method") && j.contains("preset");
  if (old) from_dist_scale(o, j);
  o.loss_scale = LossScale::kMetres;
}

}  // namespace dgkit::train
