#include "dist.hpp"

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <cstdlib>

#include "dgkit/core/error.hpp"

namespace dgkit::train {

namespace {
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0') throw UsageError(std::string("environment ") + name + "='" + v + "': expected an integer");
  return int(x);
}
}  // namespace

DistOptions DistOptions::from_env() {
  DistOptions d;
  d.world = env_int("WORLD_SIZE", 1);
  d.rank = env_int("RANK", 0);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) d.master_addr = a;
  d.master_port = env_int("MASTER_PORT", 29500);
  if (const char* f = std::getenv("DGKIT_FILE_STORE"); f && *f) d.file_store = f;
  if (d.world < 1 || d.rank < 0 || d.rank >= d.world)
    throw UsageError("RANK=" + std::to_string(d.rank) + " WORLD_SIZE=" + std::to_string(d.world) +
                     ": need 0 <= RANK < WORLD_SIZE");
  if (d.master_port < 1 || d.master_port > 65535)
    throw UsageError("MASTER_PORT=" + std::to_string(d.master_port) + ": expected 1..65535");
  return d;
}

namespace detail {

namespace {

class SingleComm final : public Comm {
 public:
  void average_gradients(const std::vector<torch::Tensor>&) override {}
  double average(double v) override { return v; }
  void barrier() override {}
};

class GlooComm final : public Comm {
 public:
  explicit GlooComm(const DistOptions& o) {
    rank_ = o.rank;
    world_ = o.world;
    c10::intrusive_ptr<::c10d::Store> store;
    if (!o.file_store.empty()) {
      store = c10::make_intrusive<::c10d::FileStore>(o.file_store, o.world);
    } else {
      ::c10d::TCPStoreOptions so;
      so.port = static_cast<std::uint16_t>(o.master_port);
      so.isServer = o.rank == 0;
      so.numWorkers = static_cast<std::size_t>(o.world);
      so.timeout = std::chrono::seconds(60);
      store = c10::make_intrusive<::c10d::TCPStore>(o.master_addr, so);
    }
    auto opts = ::c10d::ProcessGroupGloo::Options::create();
    opts->devices.push_back(::c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    pg_ = c10::make_intrusive<::c10d::ProcessGroupGloo>(store, o.rank, o.world, opts);
  }

  void average_gradients(const std::vector<torch::Tensor>& params) override {
    std::vector<torch::Tensor> grads;
    for (const auto& p : params) {
      if (!p.requires_grad()) continue;
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      grads.push_back(p.grad());
    }
    if (grads.empty()) return;
    std::vector<torch::Tensor> flat{torch::cat([&] {
      std::vector<torch::Tensor> v;
      for (const auto& g : grads) v.push_back(g.reshape(-1));
      return v;
    }())};
    pg_->allreduce(flat)->wait();
    flat[0].div_(world_);
    std::int64_t off = 0;
    for (auto& g : grads) {
      const auto n = g.numel();
      g.copy_(flat[0].slice(0, off, off + n).view_as(g));
      off += n;
    }
  }

  double average(double v) override {
    std::vector<torch::Tensor> t{torch::full({1}, v, torch::kFloat64)};
    pg_->allreduce(t)->wait();
    return t[0].item<double>() / world_;
  }

  void barrier() override { pg_->barrier()->wait(); }

 private:
  c10::intrusive_ptr<::c10d::ProcessGroupGloo> pg_;
};

}  // namespace

std::unique_ptr<Comm> make_comm(const DistOptions& opts) {
  if (opts.world <= 1) return std::make_unique<SingleComm>();
  return std::make_unique<GlooComm>(opts);
}

}  // namespace detail
}  // namespace dgkit::train
