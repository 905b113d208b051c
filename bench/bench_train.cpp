// bench_train: dgtrain's training step (C++ LibTorch) against the same network, batch and
// optimiser in Python PyTorch 1.13 (bench/train_baseline.py), as a ratio python/C++
// (>= 1.0: C++ at least as fast), with the peak resident memory of each; with --dataset, the
// loader's wait as a share of the step; and stage 2's latent inference per batch (what
// per-batch re-inference costs every step, against a cache look-up). The network is a preset's
// (default paper: the authors' EncoderWithV and NT decoder at 6×200×400, batch 32).
//   bench_train [--preset paper|cpu|cpu-small] [--steps N] [--threads N] [--dataset DIR] [--no-python]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/resource.h>

#include "dgkit/core/dataset.hpp"
#include "dgkit/train/loader.hpp"
#include "dgkit/train/nn.hpp"
#include "dgkit/train/train.hpp"
#include "net.hpp"  // detail::to_tensors: a batch as the trainer feeds it

using namespace dgkit;
using namespace dgkit::train;
using torch::Tensor;

namespace {

struct Cfg {
  TrainOptions o = preset("paper");
  int steps = 10, threads = 2;
  std::string dataset;
  bool python = true;
};

std::string joined(const std::vector<int>& v) {
  std::string s;
  for (int x : v) {
    if (!s.empty()) s += ',';
    s += std::to_string(x);
  }
  return s;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Model {
  nn::Encoder enc{nullptr};
  nn::Decoder dec{nullptr};
  std::unique_ptr<torch::optim::Adam> opt;
  explicit Model(const TrainOptions& o) {
    torch::manual_seed(0);
    enc = nn::Encoder(nn::encoder_config(o));
    dec =
        nn::Decoder(o.latent_dim, o.decoder_width,
                    nn::Scales{o.time_scale_s, o.dist_scale_m, o.speed_scale_mps, o.decoder_base == DecoderBase::kCv});
    auto p = enc->parameters();
    const auto d = dec->parameters();
    p.insert(p.end(), d.begin(), d.end());
    opt = std::make_unique<torch::optim::Adam>(p, torch::optim::AdamOptions(3e-4));
  }
  // kin: the encoder's kinematic inputs ([B] speeds, or [B, N] with the speed first); v the speeds.
  void step(const Tensor& img, const Tensor& kin, const Tensor& v, const Tensor& t, const Tensor& y, const Tensor& head,
            bool nirm) {
    const auto mask = torch::ones_like(head);
    const auto r = nn::risk(dec->forward(t, enc->forward(img, kin), v), y, head, mask, 5.0, 25.0);
    auto loss = r;
    if (nirm) loss = r + nn::grad_norm_penalty(r, dec->parameters(), /*per_tensor_mean=*/true);
    opt->zero_grad();
    loss.backward();
    opt->step();
  }
};

// Runs bench/train_baseline.py on the same network, batch and steps and prints its step times
// and the ratio python/C++. channels_last: the twin's trunk in NHWC as well (as dgtrain's with
// batch norm or none); otherwise the plain NCHW network a PyTorch user writes.
void python_twin(const Cfg& c, bool channels_last, const double cpp[2]) {
  const TrainOptions& o = c.o;
  const int kin_inputs = nn::encoder_config(o).kinematic_inputs;
  const std::string cmd = "/usr/bin/python3 " DGKIT_BENCH_DIR "/train_baseline.py --batch " + std::to_string(o.batch) +
                          " --height " + std::to_string(o.image_height) + " --width " + std::to_string(o.image_width) +
                          " --channels " + joined(o.encoder_channels) + " --kernels " + joined(o.encoder_kernels) +
                          " --strides " + joined(o.encoder_strides) + " --fc " + std::to_string(o.encoder_fc) +
                          " --decoder-width " + std::to_string(o.decoder_width) + " --kinematic-inputs " +
                          std::to_string(kin_inputs) + " --norm " + name_of(o.norm) +
                          (channels_last ? " --channels-last" : "") + " --steps " + std::to_string(c.steps) +
                          " --threads " + std::to_string(c.threads);
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int rc = p ? pclose(p) : -1;
  if (rc != 0 || out.empty()) {
    std::printf("python: baseline failed (rc %d); is python3-torch installed?\n", rc);
    return;
  }
  const auto j = nlohmann::json::parse(out);
  const double pr = j["risk_ms"], pn = j["nirm_ms"], prss = j["peak_rss_mb"];
  const char* label = channels_last ? "Python step, channels-last trunk" : "Python step";
  std::printf("%s: risk %.1f ms, risk+NIRM %.1f ms; peak RSS %.0f MB\n", label, pr, pn, prss);
  std::printf("ratio python/C++%s: risk %.2f, risk+NIRM %.2f (>= 1.0: C++ as fast or faster)\n",
              channels_last ? " (both channels-last)" : "", pr / cpp[0], pn / cpp[1]);
}

}  // namespace

int main(int argc, char** argv) {
  Cfg c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--preset") {
      c.o = preset(next());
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
  const TrainOptions& o = c.o;
  const int batch = o.batch;
  Model m(o);
  const auto img = torch::rand({batch, 6, o.image_height, o.image_width});
  const int kin_inputs = m.enc->cfg.kinematic_inputs;  // 1 + 2 P with the cpu preset's history
  const auto kin = kin_inputs == 1 ? torch::rand({batch}) * 10 : torch::rand({batch, kin_inputs}) * 10;
  const auto v = kin_inputs == 1 ? kin : kin.select(1, 0);
  const auto t = torch::linspace(3.0 / 16, 3.0, 16).unsqueeze(0).expand({batch, 16});
  const auto y = torch::randn({batch, 16, 2}) * 5;
  const auto head = torch::randn({batch, 16}) * 0.1;
  double cpp[2];
  for (int mode = 0; mode < 2; ++mode) {
    std::vector<double> times;
    for (int i = 0; i <= c.steps; ++i) {
      const double t0 = now();
      m.step(img, kin, v, t, y, head, mode == 1);
      if (i > 0) times.push_back(now() - t0);
    }
    cpp[mode] = 1e3 * median(times);
  }
  const double cpp_rss = peak_rss_mb();
  std::size_t params = 0;
  for (const auto& p : m.enc->parameters()) params += p.numel();
  std::printf(
      "model (preset %s): batch %d of 6x%dx%d, encoder %s k %s s %s (%s norm) -> %lld features + %d kinematic "
      "inputs, fc %d (%zu parameters), decoder %d, Adam, %d threads\n",
      o.preset.c_str(), batch, o.image_height, o.image_width, joined(o.encoder_channels).c_str(),
      joined(o.encoder_kernels).c_str(), joined(o.encoder_strides).c_str(), name_of(o.norm).c_str(),
      static_cast<long long>(m.enc->feature_dim()), kin_inputs, o.encoder_fc, params, o.decoder_width, c.threads);
  std::printf("C++    step: risk %.1f ms, risk+NIRM %.1f ms; peak RSS %.0f MB\n", cpp[0], cpp[1], cpp_rss);
  if (c.python) {
    python_twin(c, false, cpp);
    // The same layout as the C++ trunk: what the layout alone is worth, in either language.
    if (m.enc->cfg.channels_last) python_twin(c, true, cpp);
  }
  // Stage 2: inferring the latents of one batch (50 Adam steps with the NIRM term), which the
  // paper's code repeats every batch, against a cache look-up.
  {
    const auto gparams = m.dec->parameters();
    const double t0 = now();
    auto z = torch::randn({batch, o.latent_dim}).requires_grad_(true);
    torch::optim::Adam opt({z}, torch::optim::AdamOptions(0.1));
    for (int it = 0; it < 50; ++it) {
      const auto r = nn::risk(m.dec->forward(t, z, v), y, head, torch::ones_like(head), 5.0, 25.0);
      const auto loss = r + 0.1 * nn::grad_norm_penalty(r, gparams, true) + 1e-2 * z.pow(2).sum(1).mean();
      opt.zero_grad();
      torch::autograd::backward({loss}, {}, c10::nullopt, false, {z});
      opt.step();
    }
    const double infer = now() - t0;
    const auto cache = torch::randn({10000, o.latent_dim});
    const auto ids = torch::randint(0, 10000, {batch}, torch::kLong);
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
    SourceOptions so = source_options_of(o);  // what dgtrain loads: inputs, future, kinematic history
    so.cache_images = false;                  // worst case: decode every batch
    auto src = std::make_shared<DataSource>(ds, so);
    LoaderOptions lo;
    lo.batch = batch;
    lo.threads = 2;
    Loader loader(src, lo, 0);
    double step_s = 0;
    const double w_start = loader.wait_seconds();
    (void)loader.next();  // the first batch fills the queue
    const double w0 = loader.wait_seconds() - w_start;
    for (int i = 0; i < c.steps; ++i) {
      const double t0 = now();
      Batch b = loader.next();
      const auto bt = train::detail::to_tensors(b, src->times(), torch::kCPU, o);  // the trainer's tensors
      m.step(bt.img, bt.kin, bt.v, bt.t, bt.y, bt.head, false);
      step_s += now() - t0;
    }
    const double wait = loader.wait_seconds() - w_start - w0;
    std::printf("loader (decode every batch, 2 threads): wait %.1f ms of %.1f ms per step = %.1f %%\n",
                1e3 * wait / c.steps, 1e3 * step_s / c.steps, 100.0 * wait / std::max(step_s, 1e-9));
  }
  return 0;
}
