// dgeval throughput: evaluate() on 1 M samples x 16 points (ground-truth futures computed from
// the frames, as dgeval does) against a NumPy implementation of the same ADE/FDE
// (bench/eval_baseline.py, run with /usr/bin/python3) on the same data. Prints points/s of both,
// their ratio, and checks that both give the same ADE/FDE.
//
//   bench_eval [--samples N]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include "dgkit/core/fs.hpp"
#include "dgkit/core/pose.hpp"
#include "dgkit/metrics/ade.hpp"

namespace fs = std::filesystem;
using namespace dgkit;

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
  std::printf("ratio dgkit / NumPy: %.2fx   (target: >= 10 M points/s)\n", points / best / np_rate);
  const bool same =
      std::abs(np["ade"].get<double>() - rep.all.ade) < 1e-6 && std::abs(np["fde"].get<double>() - rep.all.fde) < 1e-6;
  std::printf("same ADE/FDE as NumPy: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}
