#pragma once
// The modules of a method (one Net per run, registered under stable names), batches as
// tensors, and the predictions of a batch (internal to train/src).
#include <torch/torch.h>

#include <vector>

#include "dgkit/train/loader.hpp"
#include "dgkit/train/nn.hpp"
#include "dgkit/train/options.hpp"
#include "dgkit/train/train.hpp"

namespace dgkit::train::detail {

using train::open_dataset;  // train.hpp
using train::open_datasets;
using train::source_options_of;

// All modules of a method, from its row of the method table: enc<k>/dec<k> (k < rip_k for an
// ensemble), critic, domain, and DIVA's qd, qx, pd, py, cd, px.
struct NetImpl : torch::nn::Module {
  NetImpl(const TrainOptions& o, int n_envs);
  // The latent the decoder of member k reads for an image (the mean of q(z_y|x) for diva).
  torch::Tensor latent(std::size_t k, const torch::Tensor& img, const torch::Tensor& v);
  const MethodInfo* info = nullptr;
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

// A batch as tensors on the device.
struct Tensors {
  torch::Tensor img, v, t, y, head, mask, env, sample;
  torch::Tensor a;    // [B] the recent acceleration (m/s², DataSource::accel)
  torch::Tensor kin;  // the encoder's kinematic input: v [B], or [B, 2] speed and acceleration
  // decoder_base "ca": [B, K, 2], constant acceleration's path minus constant velocity's,
  // (v·t + a·t²/2 held at the stop - v·t, 0). y holds the future minus base, so every stage
  // learns the deviation from constant acceleration; predictions add base back (predict()).
  // Undefined otherwise.
  torch::Tensor base;
  std::int64_t n = 0;
};
// Constant acceleration's path minus constant velocity's, [B, K, 2]: (v·t + a·t²/2 held from
// the stop on - v·t, 0) for t [B, K], v and a [B] (metrics' ca baseline, the same rule).
torch::Tensor ca_offset(const torch::Tensor& t, const torch::Tensor& v, const torch::Tensor& a);

// The batch as tensors on dev; kin holds what o's encoder takes (o.kinematics).
Tensors to_tensors(Batch& b, const std::vector<double>& times, const torch::Device& dev, const TrainOptions& o);
// Row indices of each environment present in the batch (ascending env id).
std::vector<torch::Tensor> env_rows(const Tensors& t);

// The model's trajectories for a batch, [B, K, 2] metres: the points head (traj-irm), the
// decoder on the encoder's latent, or RIP's worst-case plan over the ensemble. Call with the
// net in eval mode; the one function behind predict() and the trainer's evaluation.
torch::Tensor predict_batch(Net& net, const TrainOptions& o, const Tensors& t);

}  // namespace dgkit::train::detail
