// Conversion throughput of `dgconvert kitti` and `dgconvert robotcar` (the library pipeline
// the tools run) against bare single-threaded OpenCV loops over the same images:
// imread -> [demosaic GBRG for RobotCar] -> resize (INTER_AREA) -> imencode PNG -> write.
// `dgconvert comma2k19` (HEVC video -> 400x200 PNG) against a bare single-threaded decode loop
// of the same video (cv::VideoCapture's FFmpeg backend with its own decoding threads: decoding
// and BGR conversion alone, nothing stored).
// Prints frames/s of each and the ratio of each conversion to its bare loop.
//
//   bench_convert [--frames N] [google-benchmark flags]
//
// The drive is synthesised in a temporary folder from the bundled sample's real OXTS packets
// with photo-like 1242x375 images (smooth noise texture, so PNGs decode like real ones).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include <opencv2/videoio.hpp>

#include "bench_convert_sources.hpp"
#include "dgkit/convert/comma2k19.hpp"
#include "dgkit/convert/kitti.hpp"
#include "dgkit/convert/pipeline.hpp"
#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/fs.hpp"

namespace fs = std::filesystem;

namespace {

fs::path g_drive;
fs::path g_run;  // RobotCar sample run (Bayer 1280x960 PNGs)
fs::path g_work;
int g_frames = 154;
fs::path g_comma;  // comma2k19 segment: 1164x874 HEVC at 20 Hz
constexpr int kCommaFrames = 120;

void make_drive() {
  const fs::path sample = fs::path(DGKIT_SAMPLES_DIR) / "kitti/2011_09_26";
  g_work = fs::temp_directory_path() / ("dgkit-bench-" + std::to_string(::getpid()));
  fs::remove_all(g_work);
  fs::create_directories(g_work);
  fs::copy(sample, g_work / "2011_09_26", fs::copy_options::recursive);
  g_drive = g_work / "2011_09_26/2011_09_26_drive_0000_sync";
  fs::copy(fs::path(DGKIT_SAMPLES_DIR) / "robotcar/2014-12-09-13-21-02", g_work / "2014-12-09-13-21-02",
           fs::copy_options::recursive);
  g_run = g_work / "2014-12-09-13-21-02";
  std::mt19937 rng(7);
  const auto files = [&] {
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(g_drive / "image_02/data")) v.push_back(e.path());
    std::sort(v.begin(), v.end());
    return v;
  }();
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (static_cast<int>(i) >= g_frames) {
      fs::remove(files[i]);
      continue;
    }
    cv::Mat img = cv::imread(files[i].string(), cv::IMREAD_COLOR);
    cv::Mat noise(img.size(), CV_8UC3);
    cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(60));
    cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.2);
    img += noise;
    cv::imwrite(files[i].string(), img);
  }
}

// The .npy layout of numpy/lib/format.py (version 1.0, little-endian float64, C order).
void write_npy(const fs::path& p, const std::vector<std::int64_t>& shape, const std::vector<double>& v) {
  std::string sh = "(" + std::to_string(shape[0]) + (shape.size() > 1 ? ", " + std::to_string(shape[1]) + ")" : ",)");
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': " + sh + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary).write(out.data(), static_cast<std::streamsize>(out.size()));
}

// A straight 25 m/s drive heading north at 37.5 N (sphere-free closed-form WGS84 ECEF), the
// camera level and forward; photo-like frames (smooth noise) scrolling as the car moves.
void make_comma() {
  g_comma = g_work / "Chunk_3" / "99c94dc769b5d96e|2018-05-01--08-13-53" / "0";
  const double lat = 37.5 * std::numbers::pi / 180, lon = -122.26 * std::numbers::pi / 180, e2 = 6.69437999014e-3;
  const double n = 6378137.0 / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  const Eigen::Vector3d p0(n * std::cos(lat) * std::cos(lon), n * std::cos(lat) * std::sin(lon),
                           n * (1 - e2) * std::sin(lat));
  const Eigen::Vector3d east(-std::sin(lon), std::cos(lon), 0),
      north(-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat)),
      up(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  Eigen::Matrix3d dev;  // device axes forward, right, down in ECEF
  dev << north, east, -up;
  const Eigen::Quaterniond q(dev);
  std::vector<double> t, pos, quat, vel;
  for (int k = 0; k < kCommaFrames; ++k) {
    const Eigen::Vector3d p = p0 + north * (1.25 * k), v = north * 25.0;
    t.push_back(100.0 + 0.05 * k);
    pos.insert(pos.end(), {p.x(), p.y(), p.z()});
    quat.insert(quat.end(), {q.w(), q.x(), q.y(), q.z()});
    vel.insert(vel.end(), {v.x(), v.y(), v.z()});
  }
  const auto rows = static_cast<std::int64_t>(kCommaFrames);
  write_npy(g_comma / "global_pose/frame_times", {rows}, t);
  write_npy(g_comma / "global_pose/frame_positions", {rows, 3}, pos);
  write_npy(g_comma / "global_pose/frame_orientations", {rows, 4}, quat);
  write_npy(g_comma / "global_pose/frame_velocities", {rows, 3}, vel);
  cv::Mat world(874 + kCommaFrames * 4, 1164, CV_8UC3);
  cv::randu(world, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(world, world, cv::Size(9, 9), 3.0);
  cv::VideoWriter w((g_comma / "video.hevc").string(), cv::VideoWriter::fourcc('h', 'e', 'v', '1'), 20.0,
                    cv::Size(1164, 874));
  for (int k = 0; k < kCommaFrames; ++k) w.write(world(cv::Rect(0, 4 * (kCommaFrames - k), 1164, 874)));
}

void bare_hevc_decode(benchmark::State& state) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    cv::VideoCapture cap((g_comma / "video.hevc").string(), cv::CAP_FFMPEG);  // FFmpeg's own decoding threads
    cv::Mat img;
    while (cap.read(img)) ++frames;
  }
  state.SetItemsProcessed(frames);
}

void dgconvert_comma2k19(benchmark::State& state) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    const fs::path out = g_work / "ds_c2k";
    fs::remove_all(out);
    dgkit::convert::ConvertOptions o;
    o.threads = static_cast<int>(state.range(0));
    const auto s = dgkit::convert::convert({dgkit::convert::Comma2k19Reader({}).read(g_comma)}, "comma2k19", out, o,
                                           R"({"options":{}})");
    frames += s.frames;
  }
  state.SetItemsProcessed(frames);
}

void bare_loop(benchmark::State& state) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(g_drive / "image_02/data")) files.push_back(e.path());
  const fs::path out = g_work / "bare";
  fs::create_directories(out);
  for (auto _ : state) {
    for (const auto& f : files) {
      cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
      cv::Mat small;
      cv::resize(img, small, cv::Size(400, 200), 0, 0, cv::INTER_AREA);
      std::vector<std::uint8_t> png;
      cv::imencode(".png", small, png);
      std::ofstream(out / f.filename(), std::ios::binary)
          .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(files.size()));
}

void bare_demosaic_loop(benchmark::State& state) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(g_run / "stereo/centre")) files.push_back(e.path());
  const fs::path out = g_work / "bare_rc";
  fs::create_directories(out);
  for (auto _ : state) {
    for (const auto& f : files) {
      cv::Mat raw = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
      cv::Mat bgr, small;
      cv::cvtColor(raw, bgr, cv::COLOR_BayerGR2BGR);  // GBRG sensor pattern
      cv::resize(bgr, small, cv::Size(400, 200), 0, 0, cv::INTER_AREA);
      std::vector<std::uint8_t> png;
      cv::imencode(".png", small, png);
      std::ofstream(out / f.filename(), std::ios::binary)
          .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(files.size()));
}

void dgconvert_robotcar(benchmark::State& state) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    const fs::path out = g_work / "ds_rc";
    fs::remove_all(out);
    dgkit::convert::ConvertOptions o;
    o.threads = static_cast<int>(state.range(0));
    dgkit::convert::RobotCarOptions ro;
    ro.models = dgkit::convert::robotcar_default_models();
    ro.extrinsics = dgkit::convert::robotcar_default_extrinsics();
    const auto s = dgkit::convert::convert({dgkit::convert::RobotCarReader(ro).read(g_run)}, "robotcar", out, o,
                                           R"({"options":{}})");
    frames += s.frames;
  }
  state.SetItemsProcessed(frames);
}

void dgconvert_kitti(benchmark::State& state) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    const fs::path out = g_work / "ds";
    fs::remove_all(out);
    dgkit::convert::ConvertOptions o;
    o.threads = static_cast<int>(state.range(0));
    const auto s =
        dgkit::convert::convert({dgkit::convert::KittiReader({}).read(g_drive)}, "kitti", out, o, R"({"options":{}})");
    frames += s.frames;
  }
  state.SetItemsProcessed(frames);
}

// Console output as usual, plus the ratio of each dgconvert run to the bare loop.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    bench_sources::collect(runs);  // bench2drive, nuscenes (frames_per_s)
    for (const auto& r : runs) {
      const auto it = r.counters.find("items_per_second");
      if (it == r.counters.end()) continue;
      rates_.emplace_back(r.benchmark_name(), it->second.value);
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    double kitti = 0, robotcar = 0, hevc = 0;
    for (const auto& [n, v] : rates_) {
      if (n.rfind("bare_opencv_loop", 0) == 0) kitti = v;
      if (n.rfind("bare_demosaic_loop", 0) == 0) robotcar = v;
      if (n.rfind("bare_hevc_decode", 0) == 0) hevc = v;
    }
    std::printf(
        "\nframes/s (KITTI: 1242x375 RGB PNG, RobotCar: 1280x960 Bayer PNG -> 400x200 PNG;"
        " comma2k19: 1164x874 HEVC -> 400x200 PNG, its bare loop decodes only; threads/0 = all cores):\n");
    for (const auto& [n, v] : rates_) {
      const double base =
          n.find("robotcar") != std::string::npos || n.rfind("bare_demosaic", 0) == 0 ? robotcar : kitti;
      const bool is_hevc = n.find("comma2k19") != std::string::npos || n.rfind("bare_hevc", 0) == 0;
      const double b = is_hevc ? hevc : base;
      std::printf("  %-40s %8.1f frames/s   ratio vs its bare loop: %.2fx\n", n.c_str(), v, b > 0 ? v / b : 0.0);
    }
    bench_sources::print_ratios();
  }

 private:
  std::vector<std::pair<std::string, double>> rates_;
};

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--frames") == 0) g_frames = std::max(1, std::atoi(argv[i + 1]));
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0) {
      ++i;
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  make_drive();
  make_comma();
  bench_sources::make(g_work);
  cv::setNumThreads(1);  // the bare loop is one plain thread
  benchmark::RegisterBenchmark("bare_opencv_loop", bare_loop)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("dgconvert_kitti/threads", dgconvert_kitti)
      ->Arg(1)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("bare_demosaic_loop", bare_demosaic_loop)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("dgconvert_robotcar/threads", dgconvert_robotcar)
      ->Arg(1)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("bare_hevc_decode", bare_hevc_decode)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("dgconvert_comma2k19/threads", dgconvert_comma2k19)
      ->Arg(1)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  bench_sources::register_benchmarks();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  fs::remove_all(g_work);
  return 0;
}
