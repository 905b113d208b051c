// dgeval throughput: evaluate() on 1 M samples x 16 points (ground-truth futures computed from
// the frames, as dgeval does) against a NumPy implementation of the same ADE/FDE
// (bench/eval_baseline.py, run with /usr/bin/python3) on the same data. Prints points/s of both,
// their ratio (target: 3x), checks that both give the same ADE/FDE, and sets evaluate() against
// the machine's memory bandwidth, measured in the same run by a streaming read: the bytes it must
// read and write at least (the predicted points, 32 B each with their t and line, the samples'
// headers, the frames, the per-sample results) over the time that bandwidth needs for them.
//
//   bench_eval [--samples N]
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <memory>
#include <span>
#include <string>
#include <sys/mman.h>
#include <unistd.h>

#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/metrics/ade.hpp"

namespace fs = std::filesystem;
using namespace dgkit;

namespace {

// Streaming read of a buffer larger than the caches (best of 3, GB/s), on one thread and on all
// of TBB's: an exclusive-or of its 64-bit words, which the compiler vectorises, so that the
// memory and not the arithmetic bounds it.
std::pair<double, double> read_bandwidth(std::size_t bytes) {
  // In huge pages where the kernel has them: 4 KiB page faults would cost more than the reads.
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  bytes = (bytes + kHuge - 1) / kHuge * kHuge;
  using Word = std::uint64_t;
  std::unique_ptr<Word, decltype(&std::free)> buf(static_cast<Word*>(std::aligned_alloc(kHuge, bytes)), &std::free);
  ::madvise(buf.get(), bytes, MADV_HUGEPAGE);
  const std::span<Word> v(buf.get(), bytes / sizeof(Word));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i * 0x9E3779B97F4A7C15ULL;
  const auto sum = [&](std::size_t b, std::size_t e) {
    Word x = 0;
    for (std::size_t i = b; i < e; ++i) x ^= v[i];
    return x;
  };
  const auto best = [&](auto&& run) {
    double t = 1e300;
    for (int r = 0; r < 3; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      if (run() == 1) std::printf(" ");  // keeps the reads
      t = std::min(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return static_cast<double>(bytes) / t / 1e9;
  };
  const double one = best([&] { return sum(0, v.size()); });
  const double all = best([&] {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, v.size(), 1 << 16), Word{0},
        [&](const tbb::blocked_range<std::size_t>& r, Word acc) { return acc ^ sum(r.begin(), r.end()); },
        [](Word a, Word b) { return a ^ b; });
  });
  return {one, all};
}

}  // namespace

int main(int argc, char** argv) {
  long samples = 1'000'000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--samples") == 0) samples = std::max(1000L, std::atol(argv[i + 1]));
  const int S = 100;
  const int F = static_cast<int>(samples / S);
  const int P = 16;
  const double H = 3.0;

  // Known smooth drives: speed and yaw rate vary slowly, 10 Hz.
  Dataset ds;
  for (int s = 0; s < S; ++s) {
    Sequence seq;
    seq.info.name = "s" + std::to_string(s);
    seq.info.env = s % 2 ? "rain" : "sun";
    double x = 0, y = 0, yaw = 0.1 * s;
    for (int i = 0; i < F; ++i) {
      const double t = 0.1 * i;
      const double v = 8 + 3 * std::sin(0.05 * t + s);
      const double w = 0.2 * std::sin(0.13 * t + 0.7 * s);
      Frame f;
      f.index = i;
      f.t_ns = 1'000'000'000'000LL + static_cast<std::int64_t>(i) * 100'000'000LL;
      f.p = {x, y, 0};
      f.yaw = wrap_angle(yaw);
      f.v = {v * std::cos(yaw), v * std::sin(yaw), 0};
      f.speed = v;
      seq.frames.push_back(f);
      x += v * std::cos(yaw) * 0.1;
      y += v * std::sin(yaw) * 0.1;
      yaw += w * 0.1;
    }
    seq.info.frames = F;
    ds.sequences.push_back(std::move(seq));
  }
  FutureOptions fo;
  fo.points = P;
  fo.horizon_s = H;
  const metrics::Predictions preds = metrics::predict_constant_velocity(ds, fo);
  const double points = static_cast<double>(S) * F * P;

  double best = 1e300;
  metrics::EvalReport rep;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    rep = metrics::evaluate(ds, preds, {});
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("dgkit evaluate: %ld samples x %d points in %.3f s = %.2f M points/s (ADE %.6f, FDE %.6f, %lld scored)\n",
              static_cast<long>(S) * F, P, best, points / best / 1e6, rep.all.ade, rep.all.fde,
              static_cast<long long>(rep.all.scored));

  // Same data for NumPy.
  const fs::path dir = fs::temp_directory_path() / ("dgkit-bench-eval-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto dump = [&](const std::string& name, auto&& get) {
    std::vector<double> v;
    v.reserve(static_cast<std::size_t>(S) * F);
    for (const auto& seq : ds.sequences)
      for (const auto& f : seq.frames) v.push_back(get(f));
    std::ofstream(dir / (name + ".f64"), std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  };
  dump("t", [](const Frame& f) { return static_cast<double>(f.t_ns - 1'000'000'000'000LL) * 1e-9; });
  dump("x", [](const Frame& f) { return f.p.x(); });
  dump("y", [](const Frame& f) { return f.p.y(); });
  dump("yaw", [](const Frame& f) { return f.yaw; });
  {
    std::vector<double> v;
    v.reserve(static_cast<std::size_t>(points) * 2);
    for (const auto& smp : preds.samples)
      for (const auto& p : smp.points) {
        v.push_back(p.x);
        v.push_back(p.y);
      }
    std::ofstream(dir / "pred.f64", std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(double)));
  }
  std::ofstream(dir / "meta.json")
      << nlohmann::json{{"sequences", S}, {"frames", F}, {"points", P}, {"horizon", H}}.dump();
  const std::string cmd = "/usr/bin/python3 " + std::string(DGKIT_BENCH_DIR) + "/eval_baseline.py " + dir.string() +
                          " > " + (dir / "numpy.json").string();
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "bench_eval: NumPy baseline failed (needs /usr/bin/python3 with python3-numpy)\n");
    fs::remove_all(dir);
    return 1;
  }
  const auto np = nlohmann::json::parse(read_file(dir / "numpy.json"));
  fs::remove_all(dir);
  const double np_rate = np["points_per_s"].get<double>();
  std::printf("NumPy baseline: %.3f s = %.2f M points/s (ADE %.6f, FDE %.6f, %lld scored)\n",
              np["seconds"].get<double>(), np_rate / 1e6, np["ade"].get<double>(), np["fde"].get<double>(),
              np["scored"].get<long long>());
  std::printf("ratio dgkit / NumPy: %.2fx   (target: >= 3x)\n", points / best / np_rate);
  // What evaluate() must move at least, against a streaming read in this run.
  const double bytes = points * sizeof(metrics::PredictionPoint) +
                       static_cast<double>(preds.samples.size()) * sizeof(metrics::PredictionSample) +
                       static_cast<double>(S) * F * sizeof(Frame) +
                       static_cast<double>(rep.samples.size()) * sizeof(metrics::SampleResult);
  const auto [bw_one, bw_all] = read_bandwidth(std::size_t{512} << 20);
  std::printf(
      "memory: streaming read %.1f GB/s (1 thread), %.1f GB/s (all threads); evaluate moves >= %.0f MB, "
      "%.0f ms at %.1f GB/s: evaluate takes %.1fx that\n",
      bw_one, bw_all, bytes / 1e6, bytes / (bw_all * 1e9) * 1e3, bw_all, best / (bytes / (bw_all * 1e9)));
  const bool same =
      std::abs(np["ade"].get<double>() - rep.all.ade) < 1e-6 && std::abs(np["fde"].get<double>() - rep.all.fde) < 1e-6;
  std::printf("same ADE/FDE as NumPy: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}
