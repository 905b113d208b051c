#pragma once
// Options of a dgtrain run (docs/dgtrain.md). Torch-free: the tool, the loader and the tests
// include this without LibTorch. Defaults are the `cpu-small` preset; `paper` is the paper's
// set-up. A run's effective options are written next to every checkpoint.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "dgkit/core/enum_table.hpp"
#include "dgkit/map/route.hpp"

namespace dgkit::train {

// What one stage of a method does each step (the trainer binds one step function to each).
enum class StepKind {
  kGan,        // WGAN-GP decoder (stage 1)
  kLatents,    // inferred latents (stage 2a; one pass, no steps)
  kPretrain,   // encoder regresses the latents (stage 2b)
  kRegress,    // encoder (+ decoder) on the risk, optionally with the NIRM penalty
  kTrajIrm,    // IRMv1 on the points the encoder outputs
  kLatentIrm,  // IRMv1 regression of the latents
  kDiva,       // the DIVA objective
};
struct StageInfo {
  const char* name;
  StepKind kind;
  bool nirm = false;          // kRegress: NIRM penalty w.r.t. the decoder's parameters
  bool train_decoder = true;  // kRegress: the decoder is trained too (else frozen)
};

// Every method dgtrain knows, in --help order: one row each, with its stages and modules.
struct MethodInfo {
  const char* name;
  const char* summary;
  std::vector<StageInfo> stages;  // ensemble: the one stage repeated rip_k times (member k)
  bool critic = false;            // WGAN critic for stage gan
  bool domain_head = false;       // DAL's domain classifier behind gradient reversal
  bool diva = false;              // DIVA's encoders, priors and image decoder
  bool points_head = false;       // the encoder outputs the 2K points directly (no decoder)
  bool ensemble = false;          // rip_k members; prediction is RIP's worst-case plan
  bool mixstyle = false;          // MixStyle in the encoder trunk
  bool needs_envs = false;        // separates environments: warn when there is only one
};
const std::vector<MethodInfo>& methods();
bool is_method(const std::string& name);
// The row of a method; throws UsageError for an unknown name.
const MethodInfo& method_info(const std::string& name);

// Iterations over which latent inference measures its progress (TrainOptions::latent_tol).
inline constexpr int kLatentWindow = 25;

// The options that take one of a few names: an enum each, its names in one table (JSON, the
// messages, the docs' spellings), found by names_of(value).
enum class EncoderPool { kFlatten, kMean };
enum class DecoderBase { kNone, kCv, kCa };
enum class LrSchedule { kConstant, kCosine };
enum class GanOptimizer { kAdam, kRmsprop };
enum class LatentInit { kNormal, kZero };
enum class PenaltyNorm { kMean, kSum };
enum class Norm { kBatch, kGroup, kNone };
enum class Kinematics { kNone, kSpeed, kSpeedAccel, kHistory };
enum class Device { kCpu, kCuda };
// What the encoder sees (docs/dgtrain.md#input-ablations); "route+camera" is read as camera+route.
enum class Inputs { kCameraRoute, kRoute, kCamera, kNone };
// The scale the (m²) weights of an options file are written on (TrainOptions::loss_scale).
enum class LossScale { kMetres, kDistScale };
inline constexpr auto kInputsNames = make_enum_table<Inputs>({{Inputs::kCameraRoute, "camera+route"},
                                                              {Inputs::kCameraRoute, "route+camera"},
                                                              {Inputs::kRoute, "route"},
                                                              {Inputs::kCamera, "camera"},
                                                              {Inputs::kNone, "none"}});
inline constexpr auto kLossScaleNames =
    make_enum_table<LossScale>({{LossScale::kMetres, "metres"}, {LossScale::kDistScale, "dist_scale"}});
inline constexpr auto kEncoderPoolNames =
    make_enum_table<EncoderPool>({{EncoderPool::kFlatten, "flatten"}, {EncoderPool::kMean, "mean"}});
inline constexpr auto kDecoderBaseNames =
    make_enum_table<DecoderBase>({{DecoderBase::kNone, "none"}, {DecoderBase::kCv, "cv"}, {DecoderBase::kCa, "ca"}});
inline constexpr auto kLrScheduleNames =
    make_enum_table<LrSchedule>({{LrSchedule::kConstant, "constant"}, {LrSchedule::kCosine, "cosine"}});
inline constexpr auto kGanOptimizerNames =
    make_enum_table<GanOptimizer>({{GanOptimizer::kAdam, "adam"}, {GanOptimizer::kRmsprop, "rmsprop"}});
inline constexpr auto kLatentInitNames =
    make_enum_table<LatentInit>({{LatentInit::kNormal, "normal"}, {LatentInit::kZero, "zero"}});
inline constexpr auto kPenaltyNormNames =
    make_enum_table<PenaltyNorm>({{PenaltyNorm::kMean, "mean"}, {PenaltyNorm::kSum, "sum"}});
inline constexpr auto kNormNames =
    make_enum_table<Norm>({{Norm::kBatch, "batch"}, {Norm::kGroup, "group"}, {Norm::kNone, "none"}});
inline constexpr auto kDeviceNames = make_enum_table<Device>({{Device::kCpu, "cpu"}, {Device::kCuda, "cuda"}});
inline constexpr auto kKinematicsNames = make_enum_table<Kinematics>({{Kinematics::kNone, "none"},
                                                                      {Kinematics::kSpeed, "speed"},
                                                                      {Kinematics::kSpeedAccel, "speed+accel"},
                                                                      {Kinematics::kHistory, "history"}});
constexpr const auto& names_of(Kinematics) { return kKinematicsNames; }
constexpr const auto& names_of(Norm) { return kNormNames; }
constexpr const auto& names_of(Device) { return kDeviceNames; }
constexpr const auto& names_of(EncoderPool) { return kEncoderPoolNames; }
constexpr const auto& names_of(DecoderBase) { return kDecoderBaseNames; }
constexpr const auto& names_of(LrSchedule) { return kLrScheduleNames; }
constexpr const auto& names_of(GanOptimizer) { return kGanOptimizerNames; }
constexpr const auto& names_of(LatentInit) { return kLatentInitNames; }
constexpr const auto& names_of(PenaltyNorm) { return kPenaltyNormNames; }
constexpr const auto& names_of(Inputs) { return kInputsNames; }
constexpr const auto& names_of(LossScale) { return kLossScaleNames; }
constexpr const auto& names_of(map::RouteSource) { return map::kRouteSourceNames; }
// The name of an option enum's value (as JSON and messages write it).
template <class E>
std::string name_of(E v) {
  return std::string(names_of(v).name(v));
}

// The preset a run starts from unless told (TrainOptions' in-class defaults).
inline constexpr const char* kDefaultPreset = "cpu-small";

struct TrainOptions {
  std::string method = "ours";
  std::string preset = kDefaultPreset;  // informational: the preset the values started from

  // --- data ---
  int image_width = 100;  // encoder input size (images are resized, area interpolation)
  int image_height = 50;
  std::string routemaps;  // route-map set under DATASET/routemaps/; "" = the only one, if any;
                          // "live" = crops rendered at load time from `map` (no crop files)
  // live: the map file (OSM or OpenDRIVE, stored absolute); with several datasets one for all
  // of them or one per dataset, in the order of the datasets. A plain string in JSON is a
  // list of one ("" = none).
  std::vector<std::string> map;
  // live: the route source (none, gt-future, graph, snapped)
  map::RouteSource route = map::RouteSource::kGraph;
  bool strict_map = false;                  // live: a drivable way with a node not in the map is an error
  std::string map_cache = "none";           // live: parsed-graph cache: none, auto (next to each map) or a file
  int crop_width = 400, crop_height = 200;  // live: crop size (px) before the resize ...
  double crop_resolution = 0.5;             // ... and scale (m/px), dgraster's defaults
  double jitter_heading_deg = 0.0;          // live: crop pose turned by U(-j, j) degrees per sample ...
  double jitter_offset_m = 0.0;             // ... and moved by U(-j, j) m along and across (training only)
  std::string poses;                        // pose set under DATASET/poses/ (e.g. dgalign map's "icp"): inputs and
                                            // targets from those poses; "" = frames.csv's
  int future_points = 16;                   // query times t_k = horizon * k / points (core/future.hpp)
  double horizon_s = 3.0;
  double max_gap_s = 0.3;
  int loader_threads = 2;    // decode/normalise threads
  bool cache_images = true;  // keep decoded, resized inputs in memory when they fit in 2 GiB

  // What the encoder sees (ablations, docs/dgtrain.md#input-ablations): camera+route (the
  // paper's 6 channels), route (camera channels zero, no camera image read), camera (the
  // 3 camera channels alone; no route map read, routemaps / map ignored) or none (no image
  // read at all: no conv trunk, the head is an MLP on the kinematic inputs).
  Inputs inputs = Inputs::kCameraRoute;
  // What the encoder's head is given beside the image: "none" (nothing: the decoder still
  // takes the speed, G(t, z, v) is the method's), "speed" (the paper's v) or
  // "speed+accel": v and the recent acceleration, (v(t) - v(t - accel_window_s)) /
  // accel_window_s from past frames only (core/future.hpp past_acceleration), divided by
  // accel_scale_mps2; or "history": v, then the speeds and the heading changes at history_points
  // times over the last history_s (core/future.hpp past_motion; speeds / speed_scale_mps,
  // heading changes / 0.1 rad). Not in the paper
  // (docs/dgtrain.md#what-differs-from-the-papers-published-code).
  Kinematics kinematics = Kinematics::kSpeed;
  double accel_window_s = 0.5;
  double accel_scale_mps2 = 2.0;
  double history_s = 1.0;
  int history_points = 8;
  bool turn_balance = true;    // left and right turns drawn as often as straight driving (per env)
  double mirror = 0.0;         // probability of mirroring a training sample left <-> right (not in gan)
  double val_fraction = 0.0;   // the last share of each sequence's frames is held out (0 = none)
  std::int64_t val_every = 0;  // steps between validation passes (0 = at each stage's end only)

  // --- model --- (nn::EncoderConfig: conv k×k stride s -> norm -> LeakyReLU -> max-pool 2)
  std::vector<int> encoder_channels{16, 32, 32, 32};
  std::vector<int> encoder_kernels{5, 5, 3, 3};
  std::vector<int> encoder_strides{2, 2, 1, 1};
  EncoderPool encoder_pool = EncoderPool::kFlatten;  // the last map: flatten (keeps position) or mean
  int encoder_fc = 64;                               // hidden width of the head after the speed is concatenated
  int latent_dim = 64;                               // z
  int decoder_width = 128;                           // MLP (2+latent) -> W -> W -> W -> W/2 -> cos -> 2; paper: 512
  int critic_width = 128;                            // WGAN critic MLP width
  Norm norm = Norm::kBatch;                          // encoder normalisation: batch, group or none
  DecoderBase decoder_base = DecoderBase::kNone;     // none (the paper's G) or cv: G adds (v·t, 0) to its output;
                                                     // ca: also the targets are taken relative to constant
                                                     // acceleration (accel_window_s), added back at prediction
  double time_scale_s = 3.0;                         // decoder input t / time_scale
  double dist_scale_m = 25.0;                        // decoder output * dist_scale (and risk on positions / dist_scale)
  double speed_scale_mps = 10.0;                     // speed inputs / speed_scale

  // --- optimisation ---
  int batch = 8;     // samples per step, split evenly over the environments
  double lr = 3e-4;  // Adam, encoder/decoder stages
  // The weights below marked (m²) are on the authors' scale, the risk in metres²; the trainer
  // uses internal_weights() of them (docs/dgtrain.md#loss-scales).
  double weight_decay = 0.0;  // (m²) Adam/RMSprop L2 weight decay, every stage (the authors': 5e-4)
  // The scale the (m²) weights are written on: metres (always, once read). Options written
  // before this field existed (every dump holds method and preset) or given dist_scale hold
  // the weights on the risk in units of dist_scale_m² and are converted when read (apply_json).
  LossScale loss_scale = LossScale::kMetres;
  LrSchedule lr_schedule = LrSchedule::kConstant;  // constant or cosine (to 5 % of lr at each stage's end)
  std::int64_t steps = 100;                        // main stage (finetune / end-to-end / regression)
  std::int64_t gan_steps = -1;                     // stage 1; -1 = steps
  std::int64_t pretrain_steps = -1;                // stage 2 encoder regression; -1 = steps
  int n_critic = 5;                                // critic updates per generator update
  double gan_lr = 1e-4;
  GanOptimizer gan_optimizer = GanOptimizer::kAdam;  // adam (beta 0.5, 0.9) or rmsprop (the authors' code)
  double gan_clip = 0.0;                             // clip every gradient element to +-gan_clip in stage 1 (0 = off)
  double gp_weight = 10.0;
  double gan_start_weight = 10.0;  // 10 MSE(G(0)/dist_scale, 0): the trajectory starts at the ego
  double gan_speed_weight = 10.0;  // 10 MSE((|dG/dt(0)| - v)/speed_scale): ... at the speed v
  double gan_mirror = 0.5;         // probability of mirroring a real trajectory (y -> -y) in stage 1
  double max_speed_mps = 0.0;      // ṽ ~ U(0, max); 0 = the largest speed in the training data
  int latent_steps = 50;           // Adam iterations per latent batch (stage 2); the best iterate is kept
  double latent_tol = 0.0;         // a chunk stops early once its mean best score gained less than this
                                   // fraction over the last kLatentWindow iterations (0 = all latent_steps)
  double latent_lr = 0.1;
  LatentInit latent_init = LatentInit::kNormal;  // where inference starts: normal, z ~ N(0, I) (the authors'), or
                                                 // zero (each latent then depends on its future alone)
  double latent_lambda = 1.6e-4;    // (m²) NIRM penalty weight while inferring latents (0.1 on the risk / 25²)
  double latent_lambda2 = 6.25e-3;  // (m²) ‖z‖² weight (1e-5 on the risk / 25²; 0.01 there outweighed a 2 m error)
  int latent_batch = 64;
  double alpha = 5.0;                             // lateral weight of the risk
  double lambda = 1.6e-3;                         // (m²) NIRM / IRMv1 penalty weight (1 on the risk / 25²)
  double lambda_start = 0.0;                      // (m²) lambda at step 0, linear to lambda over lambda_warmup steps
  std::int64_t lambda_warmup = 0;                 // (0 = lambda from the start)
  PenaltyNorm penalty_norm = PenaltyNorm::kMean;  // NIRM ‖∇_w R‖²: mean (Σ_tensors mean g², the authors') or sum

  // --- baselines ---
  double mixstyle_p = 0.5;
  double mixstyle_alpha = 0.1;
  double dal_weight = 0.1;              // domain-classification loss weight (gradient reversal)
  int diva_zd_dim = 16;                 // DIVA domain latent z_d (z_y is latent_dim, fed to the decoder)
  int diva_zx_dim = 16;                 // DIVA residual latent z_x
  double diva_beta = 1.0;               // weight of the three KL terms
  std::int64_t diva_beta_warmup = 100;  // steps of linear warm-up of beta (DIVA warms it up)
  double diva_alpha_d = 2000.0;         // auxiliary domain classifier q(d | z_d), CE weight (DIVA paper)
  double diva_alpha_y = 3500.0;         // auxiliary regressor: the trajectory risk of G(t, z_y, v)
  double diva_recon_sigma = 0.1;        // std of the Gaussian pixel likelihood (inputs in [0, 1])
  int diva_recon_downsample = 4;        // the image is reconstructed at 1/this of the encoder input
  int rip_k = 5;                        // ensemble size
  int rip_steps = 50;                   // online plan optimisation
  double rip_lr = 0.1;

  // --- run ---
  std::uint64_t seed = 0;
  int threads = 0;               // torch intra-op threads; 0 = hardware concurrency
  Device device = Device::kCpu;  // cpu or cuda
  std::int64_t checkpoint_every = 50;

  std::int64_t gan_steps_effective() const { return gan_steps < 0 ? steps : gan_steps; }
  std::int64_t pretrain_steps_effective() const { return pretrain_steps < 0 ? steps : pretrain_steps; }
  bool uses_camera() const { return inputs == Inputs::kCameraRoute || inputs == Inputs::kCamera; }
  bool uses_route() const { return inputs == Inputs::kCameraRoute || inputs == Inputs::kRoute; }
  // Empty when valid, else a message naming the field, its value and the rule.
  std::string check() const;
};

// The (m²) weights as the trainer applies them, to the risk dgkit computes on positions /
// dist_scale_m, i.e. R_m / s² with s = dist_scale_m (docs/dgtrain.md#loss-scales): penalty
// weights × s², the ‖z‖² weight and weight decay / s².
struct LossWeights {
  double lambda = 0, lambda_start = 0, latent_lambda = 0, latent_lambda2 = 0, weight_decay = 0;
};
LossWeights internal_weights(const TrainOptions& o);

// Height × width of the encoder's last map for an input of height × width (blocks of conv k,
// stride s, padding k/2, then max-pool 2 except after the last); {0, 0} when it vanishes.
std::pair<int, int> encoder_map_size(int height, int width, const std::vector<int>& kernels,
                                     const std::vector<int>& strides);

// Values of a named preset (presets()); throws UsageError for an unknown name. label starts the
// message ("--preset" for dgtrain, "preset" for dgkit.Samples).
TrainOptions preset(const std::string& name, const std::string& label = "--preset");
// The presets, in --help order: cpu-small (the in-class defaults), cpu, paper.
struct PresetInfo {
  const char* name;
  const char* summary;  // for --help
};
std::vector<PresetInfo> presets();

// JSON of all fields (ordered as declared).
std::string to_json_text(const TrainOptions& o);
// The name of every field, in the one field list's order (the keys of to_json).
const std::vector<std::string>& field_names();
nlohmann::json to_json(const TrainOptions& o);
// Overrides the fields present in j; throws UsageError naming an unknown key or a bad type
// (source names the file for messages).
void apply_json(TrainOptions& o, const nlohmann::json& j, const std::string& source);

}  // namespace dgkit::train
