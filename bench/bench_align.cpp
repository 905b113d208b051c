// dgalign speed (docs/dgalign.md), two figures:
//   1. Umeyama SE(3) on 100 k associated poses (align::fit, Eigen::umeyama) against a NumPy
//      implementation of the same Umeyama (bench/align_baseline.py, /usr/bin/python3) on the
//      same data, as a ratio (target < 20 ms); both must recover the known transform;
//   2. ICP of a 10 km drive along samples/osm/oxford.osm.bz2 (chained shortest paths, 10 Hz
//      at 10 m/s), moved 3 m and turned 2 deg, back onto the map (map target with its kd-tree,
//      then fit_track; target < 1 s), with the mean distance to the road before and after.
//
// Page faults cost ~14 us each on the VMs this was written on (shared/TOOLCHAIN.md) and glibc
// returns every large buffer to the OS, so the Umeyama figure is printed twice: with the default
// allocator, then (as the figure compared with NumPy) with mallopt(M_MMAP_MAX, 0) and
// M_TRIM_THRESHOLD = -1 in this process and the same policy for the Python child
// (GLIBC_TUNABLES), so both sides run under one allocator policy.
//
//   bench_align [--poses N] [--km K]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <malloc.h>
#include <random>
#include <string>
#include <unistd.h>

#include "dgkit/align/map.hpp"
#include "dgkit/align/traj.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/map/graph.hpp"
#include "dgkit/map/route.hpp"

namespace fs = std::filesystem;
using namespace dgkit;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

int umeyama_bench(long n) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> walk(0.0, 1.0), noise(0.0, 0.05);
  std::vector<align::Pose> ref(static_cast<std::size_t>(n)), est(static_cast<std::size_t>(n));
  align::Transform truth;
  truth.rotation =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  truth.translation = {120.0, -40.0, 3.0};
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (long i = 0; i < n; ++i) {
    p += Eigen::Vector3d(walk(rng), walk(rng), 0.1 * walk(rng));
    est[static_cast<std::size_t>(i)].p = p;
    ref[static_cast<std::size_t>(i)].p =
        truth.rotation * p + truth.translation + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  const auto time_fit = [&](align::Transform& out) {
    double b = 1e300;
    for (int r = 0; r < 5; ++r) {
      const auto t0 = Clock::now();
      out = align::fit(ref, est, align::Dof::kSe3);
      b = std::min(b, ms_since(t0));
    }
    return b;
  };
  align::Transform t;
  const double best_default = time_fit(t);
  std::printf("dgkit Umeyama SE(3), %ld poses, default malloc (every large buffer page-faults anew): %.2f ms\n", n,
              best_default);
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, -1);
  ::setenv("GLIBC_TUNABLES", "glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=4294967295", 1);
  const double best = time_fit(t);
  const double rot_err = (t.rotation - truth.rotation).cwiseAbs().maxCoeff();
  const double trans_err = (t.translation - truth.translation).norm();
  std::printf(
      "dgkit Umeyama SE(3), %ld poses, malloc without mmap/trim: %.2f ms (target < 20 ms); |R - R_true| %.2e, "
      "|t - t_true| %.2e m\n",
      n, best, rot_err, trans_err);

  const fs::path dir = fs::temp_directory_path() / ("dgkit-bench-align-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto dump = [&](const std::string& name, const std::vector<align::Pose>& v) {
    std::vector<double> xyz;
    xyz.reserve(v.size() * 3);
    for (const auto& q : v) xyz.insert(xyz.end(), {q.p.x(), q.p.y(), q.p.z()});
    std::ofstream(dir / (name + ".f64"), std::ios::binary)
        .write(reinterpret_cast<const char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * sizeof(double)));
  };
  dump("ref", ref);
  dump("est", est);
  const std::string cmd = "/usr/bin/python3 " + std::string(DGKIT_BENCH_DIR) + "/align_baseline.py " + dir.string() +
                          " > " + (dir / "numpy.json").string();
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "bench_align: NumPy baseline failed (needs /usr/bin/python3 with python3-numpy)\n");
    fs::remove_all(dir);
    return 1;
  }
  const auto np = nlohmann::json::parse(read_file(dir / "numpy.json"));
  fs::remove_all(dir);
  const double np_ms = np["ms"].get<double>();
  double diff = 0;
  for (int i = 0; i < 3; ++i) {
    diff = std::max(diff, std::abs(np["t"][i].get<double>() - t.translation(i)));
    for (int k = 0; k < 3; ++k) diff = std::max(diff, std::abs(np["R"][i][k].get<double>() - t.rotation(i, k)));
  }
  std::printf("NumPy Umeyama (same data, same malloc policy): %.2f ms\n", np_ms);
  std::printf("ratio NumPy / dgkit: %.2fx faster; same transform as NumPy: %s (max diff %.1e)\n", np_ms / best,
              diff < 1e-8 ? "yes" : "NO", diff);
  return diff < 1e-8 ? 0 : 1;
}

int icp_bench(double km) {
  const std::string map = std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2";
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7560, -1.2580, 0.0});
  auto t0 = Clock::now();
  const map::RoadGraph g = map::read_osm(map, frame);
  std::printf("map: %s read in %.0f ms (not counted below)\n", map.c_str(), ms_since(t0));
  // A drive of km kilometres: shortest paths between random nodes, chained.
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, g.nodes.size() - 1);
  std::vector<map::Vec2> path;
  map::Vec2 at = g.nodes[pick(rng)];
  double length = 0;
  for (int tries = 0; length < km * 1000 && tries < 1000; ++tries) {
    const map::Vec2 to = g.nodes[pick(rng)];
    const auto leg = map::shortest_path(g, at, to, 5.0);
    if (leg.size() < 2) continue;
    for (std::size_t i = path.empty() ? 0 : 1; i < leg.size(); ++i) {
      if (!path.empty()) length += std::hypot(leg[i].x - path.back().x, leg[i].y - path.back().y);
      path.push_back(leg[i]);
      if (length >= km * 1000) break;
    }
    at = path.back();
  }
  const Sequence drive = map::synthetic_drive(path, 10.0, 10.0, frame, "drive");
  std::vector<Eigen::Vector3d> p;
  std::vector<double> yaw;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& f : drive.frames) c += f.p.head<2>();
  c /= static_cast<double>(drive.frames.size());
  const Eigen::Rotation2Dd r(2.0 * M_PI / 180);
  for (const auto& f : drive.frames) {
    const Eigen::Vector2d q = r * (f.p.head<2>() - c) + c + Eigen::Vector2d(2.4, -1.8);
    p.emplace_back(q.x(), q.y(), 0.0);
    yaw.push_back(f.yaw + 2.0 * M_PI / 180);
  }
  align::MapAlignOptions o;
  double best_target = 1e300, best_fit = 1e300, best_total = 1e300;
  align::TrackFit fit;
  std::size_t points = 0;
  for (int rep = 0; rep < 3; ++rep) {
    t0 = Clock::now();
    Eigen::Vector2d lo, hi;
    align::map_box(p, o, lo, hi);
    const align::MapTarget target(g, o, lo, hi);
    const double t_target = ms_since(t0);
    const auto t1 = Clock::now();
    fit = align::fit_track(target, p, yaw, o);
    const double t_fit = ms_since(t1);
    best_target = std::min(best_target, t_target);
    best_fit = std::min(best_fit, t_fit);
    best_total = std::min(best_total, t_target + t_fit);
    points = target.points();
  }
  std::printf(
      "ICP of a %.1f km drive (%zu poses, 2 deg + 3 m off) onto %zu map points: %.0f ms total "
      "(map points + kd-tree %.0f ms, ICP + statistics %.0f ms; target < 1000 ms)\n",
      length / 1000, p.size(), points, best_total, best_target, best_fit);
  std::printf("  %d ICP iterations; mean distance to the road %.3f m -> %.3f m, p95 %.3f -> %.3f m%s%s\n",
              fit.sequence.iterations, fit.before.mean, fit.after.mean, fit.before.p95, fit.after.p95,
              fit.refusal.empty() ? "" : "; REFUSED: ", fit.refusal.c_str());
  return fit.refusal.empty() && fit.after.mean < 0.5 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  long n = 100'000;
  double km = 10.0;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--poses") == 0) n = std::max(10L, std::atol(argv[i + 1]));
    if (std::strcmp(argv[i], "--km") == 0) km = std::max(0.5, std::atof(argv[i + 1]));
  }
  const int a = umeyama_bench(n);
  const int b = icp_bench(km);
  return a | b;
}
