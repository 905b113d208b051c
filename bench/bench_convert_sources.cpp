#include "bench_convert_sources.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "dgkit/convert/bench2drive.hpp"
#include "dgkit/convert/nuscenes.hpp"
#include "dgkit/convert/pipeline.hpp"

namespace fs = std::filesystem;

namespace bench_sources {

namespace {

fs::path g_clip;      // Bench2Drive clip, 50 frames
fs::path g_dataroot;  // nuScenes DATAROOT, the Boston scene: 49 images
fs::path g_work;
std::map<std::string, double> g_rates;

// Every .jpg below dir rewritten as a 1600x900 photo-like image (the sample's picture, upscaled,
// plus smooth noise so that it decodes like a real one).
std::vector<fs::path> photo_like(const fs::path& dir, int quality) {
  std::vector<fs::path> files;
  cv::RNG rng(7);
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".jpg") continue;
    cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_COLOR), big, noise(900, 1600, CV_8UC3);
    cv::resize(img, big, cv::Size(1600, 900), 0, 0, cv::INTER_LINEAR);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 60);
    cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.2);
    big += noise;
    cv::imwrite(e.path().string(), big, {cv::IMWRITE_JPEG_QUALITY, quality});
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void bare_jpeg_loop(benchmark::State& state, const std::vector<fs::path>& files, const fs::path& out) {
  fs::create_directories(out);
  for (auto _ : state)
    for (const auto& f : files) {
      cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR), small;
      cv::resize(img, small, cv::Size(400, 200), 0, 0, cv::INTER_AREA);
      std::vector<std::uint8_t> png;
      cv::imencode(".png", small, png);
      std::ofstream(out / (f.stem().string() + ".png"), std::ios::binary)
          .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * files.size()), benchmark::Counter::kIsRate);
}

std::vector<fs::path> g_b2d_files, g_ns_files;

void bare_b2d(benchmark::State& state) { bare_jpeg_loop(state, g_b2d_files, g_work / "bare_b2d"); }
void bare_ns(benchmark::State& state) { bare_jpeg_loop(state, g_ns_files, g_work / "bare_ns"); }

// The library pipeline the tool runs: read the input, convert (images copied at 400x200).
template <class Read>
void convert_case(benchmark::State& state, const char* kind, const Read& read) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    const fs::path out = g_work / (std::string("ds_") + kind);
    fs::remove_all(out);
    dgkit::convert::ConvertOptions o;
    o.threads = static_cast<int>(state.range(0));
    frames += dgkit::convert::convert(read(), kind, out, o, R"({"options":{}})").frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void dgconvert_bench2drive(benchmark::State& state) {
  convert_case(state, "bench2drive", [] {
    return std::vector<dgkit::convert::SourceSequence>{dgkit::convert::Bench2DriveReader({}).read(g_clip)};
  });
}

void dgconvert_nuscenes(benchmark::State& state) {
  dgkit::convert::NuScenesOptions no;
  no.locations = {"boston-seaport"};
  convert_case(state, "nuscenes", [&] { return dgkit::convert::NuScenesReader(no).read_scenes(g_dataroot); });
}

}  // namespace

void make(const fs::path& work) {
  g_work = work;
  const fs::path samples(DGKIT_SAMPLES_DIR);
  g_clip = work / "AccidentTwoWays_Town01_Route101_Weather3";
  fs::copy(samples / "bench2drive" / g_clip.filename(), g_clip, fs::copy_options::recursive);
  g_b2d_files = photo_like(g_clip, 20);  // data_collect.py writes JPEG quality 20
  g_dataroot = work / "nuscenes";
  fs::copy(samples / "nuscenes", g_dataroot, fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(g_dataroot))
    if (e.path().extension() == ".jpg" && e.path().filename().string().rfind("n008", 0) != 0) fs::remove(e.path());
  g_ns_files = photo_like(g_dataroot, 90);
}

void register_benchmarks() {
  benchmark::RegisterBenchmark("bare_jpeg_loop_bench2drive", bare_b2d)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("dgconvert_bench2drive/threads", dgconvert_bench2drive)
      ->Arg(1)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("bare_jpeg_loop_nuscenes", bare_ns)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("dgconvert_nuscenes/threads", dgconvert_nuscenes)
      ->Arg(1)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

void collect(const std::vector<benchmark::BenchmarkReporter::Run>& runs) {
  for (const auto& r : runs)
    if (const auto it = r.counters.find("frames_per_s"); it != r.counters.end())
      g_rates[r.benchmark_name()] = it->second.value;
}

void print_ratios() {
  if (g_rates.empty()) return;
  std::printf("\nframes/s (Bench2Drive: 1600x900 JPEG q20, nuScenes: 1600x900 JPEG q90 -> 400x200 PNG):\n");
  for (const char* src : {"bench2drive", "nuscenes"}) {
    double b = 0.0;  // the bare loop's rate (names carry suffixes such as "/real_time")
    for (const auto& [n, v] : g_rates)
      if (n.rfind(std::string("bare_jpeg_loop_") + src, 0) == 0) b = v;
    for (const auto& [n, v] : g_rates) {
      if (n.find(src) == std::string::npos) continue;
      std::printf("  %-40s %8.1f frames/s   ratio vs its bare loop: %.2fx\n", n.c_str(), v, b > 0 ? v / b : 0.0);
    }
  }
}

}  // namespace bench_sources
