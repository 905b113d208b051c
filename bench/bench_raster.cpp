// Speed of dgraster's crops (docs/dgraster.md#speed), three figures as ratios against
// baselines measured in the same run, on samples/osm/oxford.osm.bz2:
//   1. ms per 400x200 crop with the route layer, one core, in memory (target <= 1 ms);
//   2. against the way Python tools draw (l5kit, trajdata: cull all polylines by bounding box
//      in NumPy, transform, cv2.polylines with anti-aliasing and sub-pixel shift, one layer for
//      roads and one for the route): bench/raster_baseline.py, run by /usr/bin/python3 on the
//      same crops (target >= 2.5x faster, issue #16's restated one); also the same algorithm transcribed to C++, the
//      stricter comparison, whose pixels must match the Python's;
//   3. cost per crop with the map tiled 10x (5 x 2 copies) against 1x (target <= 1.3x);
//   4. crops per second stored by run_batch (dgraster batch's code: routes, drawing, PNG files
//      or packs (--store packed), atomic files, all threads) against the Python baseline drawing
//      and cv2.imwrite-ing the same crops in one process (target >= 5x);
//   5. setup (read, surface, first crop), memory and ms per crop on Oxford, 10x and 100x tiled
//      copies of it, whole-map union against lazy tiles (bench_raster_mapsize.cpp; targets at
//      100x: setup and memory <= 2x Oxford's, ms per crop <= 1.3x).
//
//   bench_raster [--crops N] [--repeat R] [--only-draw | --only-batch | --only-map-size]
//                [--no-old-at-100] [--keep-maps DIR]
// --only-draw: figures 1-3 (drawing in memory); --only-batch: figure 4 (drawing + storage);
// --only-map-size: figure 5. Each --only-* still runs the Python baseline it compares with.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <tbb/task_arena.h>
#include <unistd.h>

#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/raster.hpp"
#include "dgkit/map/route.hpp"
#include "dgkit/rasterize/surface.hpp"
#include "bench_raster_mapsize.hpp"

using namespace dgkit;
using namespace dgkit::map;
using namespace dgkit::rasterize;

namespace {

using Clock = std::chrono::steady_clock;

struct Polyline {
  std::vector<Vec2> pts;
  double width = 0;
  double min_x, min_y, max_x, max_y;
};

std::vector<Polyline> polylines_of(const RoadGraph& g, int nx, int ny, double dx, double dy) {
  std::vector<Polyline> out;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      for (const auto& w : g.ways) {
        Polyline p;
        p.width = w.width_m;
        for (auto n : w.nodes) p.pts.push_back({g.nodes[n].x + i * dx, g.nodes[n].y + j * dy});
        p.min_x = p.max_x = p.pts[0].x;
        p.min_y = p.max_y = p.pts[0].y;
        for (const auto& q : p.pts) {
          p.min_x = std::min(p.min_x, q.x);
          p.max_x = std::max(p.max_x, q.x);
          p.min_y = std::min(p.min_y, q.y);
          p.max_y = std::max(p.max_y, q.y);
        }
        out.push_back(std::move(p));
      }
  return out;
}

// The Python-tools way (l5kit/trajdata): every polyline of the map is culled by its bounding
// box against the window's, the survivors transformed to pixels, drawn with cv::polylines.
void baseline_crop(const std::vector<Polyline>& map, const Pose2& ego, const std::vector<Vec2>& route,
                   const CropOptions& o, double radius, cv::Mat& road, cv::Mat& rt) {
  road.create(o.height, o.width, CV_8UC1);
  rt.create(o.height, o.width, CV_8UC1);
  road.setTo(0);
  rt.setTo(0);
  const double c = std::cos(ego.yaw), s = std::sin(ego.yaw);
  constexpr int kShift = 4;
  constexpr double kScale = 1 << kShift;
  const auto px = [&](Vec2 p) {
    const double dx = p.x - ego.x, dy = p.y - ego.y;
    const double x = c * dx + s * dy, y = -s * dx + c * dy;
    return cv::Point(static_cast<int>(std::lround((o.ego_u * o.width + x / o.resolution) * kScale)),
                     static_cast<int>(std::lround((o.ego_v * o.height - y / o.resolution) * kScale)));
  };
  std::vector<cv::Point> pts;
  for (const auto& p : map) {
    if (p.max_x < ego.x - radius || p.min_x > ego.x + radius || p.max_y < ego.y - radius || p.min_y > ego.y + radius)
      continue;
    pts.clear();
    for (const auto& q : p.pts) pts.push_back(px(q));
    const cv::Point* d = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::polylines(road, &d, &n, 1, false, cv::Scalar(255),
                  std::max(1, static_cast<int>(std::lround(p.width / o.resolution))), cv::LINE_AA, kShift);
  }
  pts.clear();
  for (const auto& q : route) pts.push_back(px(q));
  if (pts.size() >= 2) {
    const cv::Point* d = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::polylines(rt, &d, &n, 1, false, cv::Scalar(255),
                  std::max(1, static_cast<int>(std::lround(o.route_width_m / o.resolution))), cv::LINE_AA, kShift);
  }
}

template <class T>
void write_raw(const std::filesystem::path& f, const std::vector<T>& v) {
  std::ofstream(f, std::ios::binary)
      .write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}

// Runs bench/raster_baseline.py on the same map, poses and routes; its JSON, or null.
nlohmann::json python_baseline(const std::vector<Polyline>& map, const std::vector<Pose2>& poses,
                               const std::vector<std::vector<Vec2>>& routes, const CropOptions& o, double radius,
                               int repeat) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("dgkit-bench-raster-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<double> pts, widths, pose, rpts;
  std::vector<std::int64_t> off{0}, roff{0};
  for (const auto& p : map) {
    for (const auto& q : p.pts) pts.insert(pts.end(), {q.x, q.y});
    off.push_back(static_cast<std::int64_t>(pts.size() / 2));
    widths.push_back(p.width);
  }
  for (std::size_t i = 0; i < poses.size(); ++i) {
    pose.insert(pose.end(), {poses[i].x, poses[i].y, poses[i].yaw});
    for (const auto& q : routes[i]) rpts.insert(rpts.end(), {q.x, q.y});
    roff.push_back(static_cast<std::int64_t>(rpts.size() / 2));
  }
  write_raw(dir / "poly_pts.f64", pts);
  write_raw(dir / "poly_off.i64", off);
  write_raw(dir / "poly_w.f64", widths);
  write_raw(dir / "poses.f64", pose);
  write_raw(dir / "route_pts.f64", rpts);
  write_raw(dir / "route_off.i64", roff);
  std::ofstream(dir / "meta.json") << nlohmann::json{{"width", o.width},           {"height", o.height},
                                                     {"resolution", o.resolution}, {"ego_u", o.ego_u},
                                                     {"ego_v", o.ego_v},           {"route_width_m", o.route_width_m},
                                                     {"radius", radius},           {"repeat", repeat}}
                                          .dump();
  const std::string cmd = "OMP_NUM_THREADS=1 /usr/bin/python3 " + std::string(DGKIT_BENCH_DIR) +
                          "/raster_baseline.py " + dir.string() + " > " + (dir / "out.json").string();
  nlohmann::json out;
  if (std::system(cmd.c_str()) == 0) {
    std::ifstream in(dir / "out.json");
    out = nlohmann::json::parse(in, nullptr, false);
    if (out.is_discarded()) out = nullptr;
  }
  fs::remove_all(dir);
  return out;
}

namespace fs = std::filesystem;

int tbb_threads() { return tbb::this_task_arena::max_concurrency(); }

// dgraster batch's own code (run_batch: routes, drawing, PNG, atomic files) on a one-sequence
// dataset of the bench poses, written to a temporary folder; best of repeat, ms per crop.
double batch_ms_per_crop(const RoadGraph& g, const Scene& scene, const std::vector<Pose2>& poses,
                         const CropOptions& opts, int repeat, CropStore store) {
  Dataset ds;
  ds.root = fs::temp_directory_path() / ("dgkit-bench-batch-" + std::to_string(::getpid()));
  Sequence seq;
  seq.info.name = "bench";
  seq.info.env = "bench";
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Frame f;
    f.index = static_cast<std::int64_t>(i);
    f.t_ns = static_cast<std::int64_t>(i) * 100'000'000;
    f.p = {poses[i].x, poses[i].y, 0.0};
    f.yaw = poses[i].yaw;
    seq.frames.push_back(f);
  }
  ds.sequences.push_back(std::move(seq));
  BatchOptions bo;
  bo.crop = opts;
  bo.route.source = RouteSource::kGraph;
  bo.store = store;
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    fs::remove_all(ds.root);  // run_batch keeps existing crops (resume): start empty
    const auto t0 = Clock::now();
    (void)run_batch(ds, g, scene, bo, {{"bench", 1}});
    best = std::min(
        best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / static_cast<double>(poses.size()));
  }
  fs::remove_all(ds.root);
  return best;
}

template <class F>
double ms_per(int n, int repeat, F&& f) {
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) f(i);
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / n);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && !std::strcmp(argv[1], "--map-size-case")) return bench::map_size_case(argc, argv);
  int crops = 400, repeat = 3;
  bool only_map_size = false, only_draw = false, only_batch = false, old_at_100 = true;
  const char* keep_maps = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--only-map-size")) only_map_size = true;
    if (!std::strcmp(argv[i], "--only-draw")) only_draw = true;
    if (!std::strcmp(argv[i], "--only-batch")) only_batch = true;
    if (!std::strcmp(argv[i], "--no-old-at-100")) old_at_100 = false;
    if (i + 1 >= argc) continue;
    if (!std::strcmp(argv[i], "--crops")) crops = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--keep-maps")) keep_maps = argv[i + 1];
  }
  if (only_map_size) return bench::map_size_series(argv[0], crops, repeat, old_at_100, keep_maps);
  set_denormal_flags_for_this_thread();
  const LocalFrame frame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0});
  auto t0 = Clock::now();
  const RoadGraph g = read_osm(std::string(DGKIT_SAMPLES_DIR) + "/osm/oxford.osm.bz2", frame);
  const double t_read = std::chrono::duration<double>(Clock::now() - t0).count();
  t0 = Clock::now();
  RoadSurface surface = build_road_surface(g);
  const double t_surface = std::chrono::duration<double>(Clock::now() - t0).count();
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  for (const auto& p : g.nodes) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const double dx = max_x - min_x + 200, dy = max_y - min_y + 200;
  const RoadSurface tiled = tile_surface(surface, 5, 2, dx, dy);
  t0 = Clock::now();
  const Scene scene1(surface);
  const double t_scene = std::chrono::duration<double>(Clock::now() - t0).count();
  const Scene scene10(tiled);

  // Poses on the graph's edges (heading along them) with graph routes to a fixed goal.
  const CropOptions opts;
  std::mt19937 rng(42);
  std::vector<Pose2> poses;
  std::vector<std::vector<Vec2>> routes;
  Router router(g);
  const Edge& ge = g.edges[g.edges.size() / 2];
  router.set_goal(g.nodes[ge.to], -100.0, 20.0);
  std::size_t with_route = 0;
  while (static_cast<int>(poses.size()) < crops) {
    const Edge& e = g.edges[std::uniform_int_distribution<std::size_t>(0, g.edges.size() - 1)(rng)];
    const double t = std::uniform_real_distribution<double>(0, 1)(rng);
    const Vec2 a = g.nodes[e.from], b = g.nodes[e.to];
    const Pose2 p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), std::atan2(b.y - a.y, b.x - a.x)};
    poses.push_back(p);
    routes.push_back(router.route_from(p, 20.0, 320.0));
    with_route += routes.back().size() >= 2;
  }
  t0 = Clock::now();
  for (const auto& p : poses) (void)router.route_from(p, 20.0, 320.0);
  const double route_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / crops;

  Rasterizer r1(scene1, opts), r10(scene10, opts);
  CropImage img;
  std::size_t cand_outline = 0, cand_triangles = 0;
  const double ours1 = ms_per(crops, repeat, [&](int i) {
    r1.render(poses[i], routes[i], img);
    cand_outline += r1.last_outline();
    cand_triangles += r1.last_triangles();
  });
  const double ours10 = ms_per(crops, repeat, [&](int i) { r10.render(poses[i], routes[i], img); });
  // What a crop costs before anything is drawn (a window 1000 km from the map: no candidates,
  // no route): clearing the three coverage layers, the 8-bit conversion and the interleave.
  const Pose2 nowhere{1e6, 1e6, 0.3};
  const double fixed_ms = ms_per(crops, repeat, [&](int) { r1.render(nowhere, {}, img); });
  double png_ms = ms_per(std::min(crops, 100), 1,
                         [&](int i) {
                           r1.render(poses[i], routes[i], img);
                           (void)encode_png(img);
                         }) -
                  ours1;

  const auto map1 = polylines_of(g, 1, 1, 0, 0), map10 = polylines_of(g, 5, 2, dx, dy);
  const double radius = r1.window_disc(poses[0]).second + 10.0;  // ego-centred box, as the tools do
  cv::Mat road, rt;
  const double base1 =
      ms_per(crops, repeat, [&](int i) { baseline_crop(map1, poses[i], routes[i], opts, radius, road, rt); });
  const double base10 =
      ms_per(crops, repeat, [&](int i) { baseline_crop(map10, poses[i], routes[i], opts, radius, road, rt); });
  long long checksum = 0;
  for (int i = 0; i < crops; ++i) {
    baseline_crop(map1, poses[i], routes[i], opts, radius, road, rt);
    checksum += static_cast<long long>(cv::sum(road)[0] + cv::sum(rt)[0]);
  }
  const double batch_ms = only_draw ? 0.0 : batch_ms_per_crop(g, scene1, poses, opts, repeat, CropStore::kPng);
  const double packed_ms = only_draw ? 0.0 : batch_ms_per_crop(g, scene1, poses, opts, repeat, CropStore::kPacked);
  const auto py = python_baseline(map1, poses, routes, opts, radius, repeat);
  if (py.is_null()) {
    std::fprintf(stderr, "bench_raster: the Python baseline failed (needs /usr/bin/python3 with python3-opencv)\n");
    return 1;
  }
  const double py1 = py["ms_per_crop"].get<double>();
  const long long py_sum = py["checksum"].get<long long>();

  std::printf(
      "dgraster bench: samples/osm/oxford.osm.bz2, %d crops of %dx%d px at %g m/px with road, edge and route layers,\n"
      "one core, in memory, best of %d runs (%zu crops with a graph route)\n",
      crops, opts.width, opts.height, opts.resolution, repeat, with_route);
  std::printf(
      "setup: read %.2f s, CGAL union+triangulation %.2f s (%zu triangles, %zu edge segments), Embree scene %.3f s\n",
      t_read, t_surface, surface.triangles.size(), surface.boundary.size(), t_scene);
  const double per_crop = 1.0 / (crops * repeat);
  std::printf(
      "1. ms per crop: %.3f ms (target 1 ms: %.2fx of target; per crop %.0f outline edges and %.0f triangles over "
      "the window's left side)\n",
      ours1, ours1 / 1.0, static_cast<double>(cand_outline) * per_crop, static_cast<double>(cand_triangles) * per_crop);
  std::printf(
      "2. Python baseline (NumPy cull + cv2.polylines AA, l5kit/trajdata style, 2 layers; OpenCV %s, 1 thread): "
      "%.3f ms per crop; dgraster %.2fx faster (target >= 2.5x)\n",
      py["cv2"].get<std::string>().c_str(), py1, py1 / ours1);
  std::printf(
      "   the same algorithm in C++: %.3f ms per crop; dgraster %.2fx faster; its pixels %s the Python's (sums %lld, "
      "%lld)\n",
      base1, base1 / ours1, std::llabs(checksum - py_sum) <= checksum / 10000 ? "match" : "DO NOT MATCH", checksum,
      py_sum);
  std::printf(
      "3. map 10x larger (5x2 tiles, %zu triangles): %.3f ms per crop = %.2fx the 1x time (target <= 1.3x); baseline "
      "%.3f ms = %.2fx\n",
      tiled.triangles.size(), ours10, ours10 / ours1, base10, base10 / base1);
  std::printf(
      "   of it, fixed per crop (empty window: 3 empty integer layers to 8 bits, interleave): %.3f ms; "
      "10x the Python baseline is %.3f ms per crop\n",
      fixed_ms, py1 / 10.0);
  std::printf("not timed above: graph route %.3f ms per crop, PNG encoding %.3f ms per crop\n", route_ms, png_ms);
  const double py_written = py["ms_per_crop_written"].get<double>();
  if (!only_draw)
    std::printf(
        "4. batch, crops drawn and stored: dgraster run_batch (graph routes, %d threads) --store packed %.0f crops/s, "
        "--store png %.0f crops/s; Python draw + cv2.imwrite (1 process) %.0f crops/s: packed %.2fx, png %.2fx "
        "(target >= 5x)\n",
        tbb_threads(), 1e3 / packed_ms, 1e3 / batch_ms, 1e3 / py_written, py_written / packed_ms,
        py_written / batch_ms);
  std::fflush(stdout);
  const int fig5 = only_draw || only_batch ? 0 : bench::map_size_series(argv[0], crops, repeat, old_at_100, keep_maps);
  return std::llabs(checksum - py_sum) <= checksum / 10000 && fig5 == 0 ? 0 : 1;
}
