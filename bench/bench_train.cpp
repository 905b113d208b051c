// bench_train: dgtrain's training step (C++ LibTorch) against the same model, batch and
// optimiser in Python PyTorch 1.13 (bench/train_baseline.py), as a ratio python/C++
// (>= 1.0: C++ at least as fast); with --dataset, the loader's wait as a share of the step;
// and stage 2's latent inference per batch (what per-batch re-inference costs every step,
// against a cache look-up).
//   bench_train [--size paper|small] [--steps N] [--threads N] [--dataset DIR] [--no-python]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "dgkit/core/dataset.hpp"
#include "dgkit/train/loader.hpp"
#include "dgkit/train/nn.hpp"
#include "dgkit/train/train.hpp"

using namespace dgkit;
using namespace dgkit::train;
using torch::Tensor;

namespace {

struct Cfg {
  int batch = 32, height = 200, width = 400, fc = 256, dec = 512, steps = 10, threads = 2;
  std::vector<int> channels{64, 128, 256, 64};
  std::string dataset;
  bool python = true;
};

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Model {
  nn::Encoder enc{nullptr};
  nn::Decoder dec{nullptr};
  std::unique_ptr<torch::optim::Adam> opt;
  explicit Model(const Cfg& c) {
    torch::manual_seed(0);
    nn::EncoderConfig ec;
    ec.channels = c.channels;
    ec.fc = c.fc;
    enc = nn::Encoder(ec);
    dec = nn::Decoder(64, c.dec, nn::Scales{});
    auto p = enc->parameters();
    const auto d = dec->parameters();
    p.insert(p.end(), d.begin(), d.end());
    opt = std::make_unique<torch::optim::Adam>(p, torch::optim::AdamOptions(3e-4));
  }
  void step(const Tensor& img, const Tensor& v, const Tensor& t, const Tensor& y, const Tensor& head, bool nirm) {
    const auto mask = torch::ones_like(head);
    const auto r = nn::risk(dec->forward(t, enc->forward(img, v), v), y, head, mask, 5.0, 25.0);
    auto loss = r;
    if (nirm) loss = r + nn::grad_norm_penalty(r, dec->parameters());
    opt->zero_grad();
    loss.backward();
    opt->step();
  }
};

}  // namespace

int main(int argc, char** argv) {
  Cfg c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--size") {
      if (next() == "small") {
        c.height = 50, c.width = 100, c.channels = {8, 16, 32, 32}, c.fc = 64, c.dec = 128, c.batch = 8;
      }
    } else if (a == "--steps") {
      c.steps = std::stoi(next());
    } else if (a == "--threads") {
      c.threads = std::stoi(next());
    } else if (a == "--dataset") {
      c.dataset = next();
    } else if (a == "--no-python") {
      c.python = false;
    } else {
      std::fprintf(stderr, "bench_train: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  init_runtime(c.threads);
  Model m(c);
  const auto img = torch::rand({c.batch, 6, c.height, c.width});
  const auto v = torch::rand({c.batch}) * 10;
  const auto t = torch::linspace(3.0 / 16, 3.0, 16).unsqueeze(0).expand({c.batch, 16});
  const auto y = torch::randn({c.batch, 16, 2}) * 5;
  const auto head = torch::randn({c.batch, 16}) * 0.1;
  double cpp[2];
  for (int mode = 0; mode < 2; ++mode) {
    std::vector<double> times;
    for (int i = 0; i <= c.steps; ++i) {
      const double t0 = now();
      m.step(img, v, t, y, head, mode == 1);
      if (i > 0) times.push_back(now() - t0);
    }
    cpp[mode] = 1e3 * median(times);
  }
  std::string chans;
  for (int ch : c.channels) chans += (chans.empty() ? "" : ",") + std::to_string(ch);
  std::printf("model: batch %d of 6x%dx%d, encoder %s fc %d, decoder %d, Adam, %d threads\n", c.batch, c.height,
              c.width, chans.c_str(), c.fc, c.dec, c.threads);
  std::printf("C++    step: risk %.1f ms, risk+NIRM %.1f ms\n", cpp[0], cpp[1]);
  if (c.python) {
    const std::string cmd = "/usr/bin/python3 " DGKIT_BENCH_DIR "/train_baseline.py --batch " + std::to_string(c.batch) +
                            " --height " + std::to_string(c.height) + " --width " + std::to_string(c.width) +
                            " --channels " + chans + " --fc " + std::to_string(c.fc) + " --decoder-width " +
                            std::to_string(c.dec) + " --steps " + std::to_string(c.steps) + " --threads " +
                            std::to_string(c.threads);
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[512];
    while (p && fgets(buf, sizeof buf, p)) out += buf;
    const int rc = p ? pclose(p) : -1;
    if (rc != 0 || out.empty()) {
      std::printf("python: baseline failed (rc %d); is python3-torch installed?\n", rc);
    } else {
      const auto j = nlohmann::json::parse(out);
      const double pr = j["risk_ms"], pn = j["nirm_ms"];
      std::printf("Python step: risk %.1f ms, risk+NIRM %.1f ms\n", pr, pn);
      std::printf("ratio python/C++: risk %.2f, risk+NIRM %.2f (>= 1.0: C++ as fast or faster)\n", pr / cpp[0], pn / cpp[1]);
    }
  }
  // Stage 2: inferring the latents of one batch (50 Adam steps with the NIRM term), which the
  // paper's code repeats every batch, against a cache look-up.
  {
    const auto gparams = m.dec->parameters();
    const double t0 = now();
    auto z = torch::zeros({c.batch, 64}).requires_grad_(true);
    torch::optim::Adam opt({z}, torch::optim::AdamOptions(0.1));
    for (int it = 0; it < 50; ++it) {
      const auto r = nn::risk(m.dec->forward(t, z, v), y, head, torch::ones_like(head), 5.0, 25.0);
      const auto loss = r + nn::grad_norm_penalty(r, gparams) + 1e-2 * z.pow(2).sum(1).mean();
      opt.zero_grad();
      torch::autograd::backward({loss}, {}, c10::nullopt, false, {z});
      opt.step();
    }
    const double infer = now() - t0;
    const auto cache = torch::randn({10000, 64});
    const auto ids = torch::randint(0, 10000, {c.batch}, torch::kLong);
    const double t1 = now();
    for (int i = 0; i < 100; ++i) (void)cache.index_select(0, ids);
    const double look = (now() - t1) / 100;
    std::printf("stage 2 latents per batch: re-inference %.1f ms, cached look-up %.3f ms (%.0fx)\n", infer * 1e3,
                look * 1e3, infer / std::max(look, 1e-9));
  }
  if (!c.dataset.empty()) {
    ReadOptions ro;
    ro.verify_checksums = false;
    auto ds = std::make_shared<Dataset>(read_dataset(c.dataset, ro));
    SourceOptions so;
    so.width = c.width;
    so.height = c.height;
    so.cache_images = false;  // worst case: decode every batch
    auto src = std::make_shared<DataSource>(ds, so);
    LoaderOptions lo;
    lo.batch = c.batch;
    lo.threads = 2;
    Loader loader(src, lo, 0);
    double step_s = 0;
    const double w_start = loader.wait_seconds();
    (void)loader.next();  // the first batch fills the queue
    const double w0 = loader.wait_seconds() - w_start;
    for (int i = 0; i < c.steps; ++i) {
      const double t0 = now();
      Batch b = loader.next();
      const auto bi = torch::from_blob(b.images.data(), {b.n, 6, b.height, b.width});
      const auto bv = torch::from_blob(b.speed.data(), {b.n});
      const auto by = torch::from_blob(b.future.data(), {b.n, b.k, 2});
      const auto bh = torch::from_blob(b.heading.data(), {b.n, b.k});
      const auto bt = t.slice(0, 0, b.n);
      m.step(bi, bv, bt, by, bh, false);
      step_s += now() - t0;
    }
    const double wait = loader.wait_seconds() - w_start - w0;
    std::printf("loader (decode every batch, 2 threads): wait %.1f ms of %.1f ms per step = %.1f %%\n",
                1e3 * wait / c.steps, 1e3 * step_s / c.steps, 100.0 * wait / std::max(step_s, 1e-9));
  }
  return 0;
}
