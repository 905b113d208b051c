#pragma once
// Data-parallel gradient averaging over c10d ProcessGroupGloo (internal to dgkit::train).
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "dgkit/train/train.hpp"

namespace dgkit::train::detail {

class Comm {
 public:
  virtual ~Comm() = default;
  int rank() const { return rank_; }
  int world() const { return world_; }
  // Averages the gradients of params over all ranks (undefined gradients count as zero).
  virtual void average_gradients(const std::vector<torch::Tensor>& params) = 0;
  // Mean over ranks of a scalar.
  virtual double average(double v) = 0;
  virtual void barrier() = 0;

 protected:
  int rank_ = 0, world_ = 1;
};

// A no-op for world == 1; else a Gloo process group over a TCPStore (or FileStore).
std::unique_ptr<Comm> make_comm(const DistOptions& opts);

}  // namespace dgkit::train::detail
