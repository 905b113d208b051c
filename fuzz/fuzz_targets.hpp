#pragma once
// One entry point per fuzzed parser, shared by the libFuzzer executables (fuzz/fuzz_*.cpp) and
// the regression test (tests/unit/test_fuzz_regressions.cpp). Each feeds bytes to a parser;
// the only exceptions a parser may throw on bad input are DataError and UsageError, which are
// swallowed here. Anything else escapes (and is a finding).
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>

#include "dgkit/convert/carla.hpp"
#include "dgkit/convert/kitti.hpp"
#include "dgkit/convert/robotcar.hpp"
#include "dgkit/core/checksum.hpp"
#include "dgkit/core/dataset.hpp"
#include "dgkit/core/error.hpp"
#include "dgkit/core/text.hpp"
#include "dgkit/metrics/predictions.hpp"

namespace dgkit::fuzz {

namespace fs = std::filesystem;

// A per-process scratch folder, removed at exit.
inline const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("dgkit-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("dgkit-fuzz-" + std::to_string(::getpid())), ec);
    });
    return d;
  }();
  return dir;
}

inline void put(const fs::path& p, const std::uint8_t* d, std::size_t n) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(d), static_cast<std::streamsize>(n));
}

template <class F>
void expect_only_data_errors(F&& f) {
  try {
    f();
  } catch (const DataError&) {
  } catch (const UsageError&) {}
}

// (1) One OXTS packet line, then its pose.
inline void oxts_line(const std::uint8_t* d, std::size_t n) {
  const std::string_view line(reinterpret_cast<const char*>(d), n);
  expect_only_data_errors([&] {
    const auto p = convert::parse_oxts_line(line, "fuzz.txt", 1);
    (void)convert::pose_from_oxts(p, 0, 0);
  });
}

// (2) KITTI timestamps.txt and the date-time token parser.
inline void kitti_timestamps(const std::uint8_t* d, std::size_t n) {
  const std::string_view s(reinterpret_cast<const char*>(d), n);
  std::int64_t ns = 0;
  (void)text::parse_datetime_ns(s, ns);
  const auto nl = s.find('\n');
  if (nl != std::string_view::npos) (void)text::parse_datetime_ns(s.substr(0, nl), ns);
  const fs::path f = scratch() / "timestamps.txt";
  put(f, d, n);
  expect_only_data_errors([&] { (void)convert::read_kitti_timestamps(f); });
}

// (3) RobotCar gps/ins.csv, vo/vo.csv and stereo.timestamps: every parser gets every input.
inline void robotcar(const std::uint8_t* d, std::size_t n) {
  const fs::path f = scratch() / "robotcar.csv";
  put(f, d, n);
  expect_only_data_errors([&] { (void)convert::read_robotcar_ins(f); });
  expect_only_data_errors([&] { (void)convert::read_robotcar_vo(f); });
  expect_only_data_errors([&] { (void)convert::read_robotcar_timestamps(f); });
}

// (4a) One CARLA measurement file (gzip-compressed if it starts with the gzip magic).
inline void carla_json(const std::uint8_t* d, std::size_t n) {
  const fs::path seq = scratch() / "carla_seq", m = seq / "measurements";
  fs::remove_all(seq);
  fs::create_directories(m);
  const bool gz = n >= 2 && d[0] == 0x1f && d[1] == 0x8b;
  put(m / (gz ? "0001.json.gz" : "0001.json"), d, n);
  expect_only_data_errors([&] { (void)convert::CarlaReader({}).read(seq); });
}

// (4b) A CARLA recorder .log file, read as dgconvert does (with an empty image folder).
inline void carla_recorder(const std::uint8_t* d, std::size_t n) {
  const fs::path f = scratch() / "recorder.log", images = scratch() / "recorder_images";
  fs::create_directories(images);
  put(f, d, n);
  convert::CarlaOptions opts;
  opts.image_dir = images;
  expect_only_data_errors([&] { (void)convert::CarlaReader(opts).read(f); });
}

// (5) dataset.json.
inline void manifest(const std::uint8_t* d, std::size_t n) {
  const std::string s(reinterpret_cast<const char*>(d), n);
  expect_only_data_errors([&] { (void)parse_manifest(s, "dataset.json"); });
}

// (6) frames.csv read as part of a whole dataset: the manifest lists the input's size and
// digest and one sequence per distinct first column (with its row count), images by
// reference, so the frames table parser, not the checksum, sees the mutations.
inline void dataset(const std::uint8_t* d, std::size_t n) {
  const fs::path root = scratch() / "dataset";
  fs::remove_all(root);
  fs::create_directories(root);
  put(root / "frames.csv", d, n);
  const std::string_view s(reinterpret_cast<const char*>(d), n);
  std::map<std::string, std::int64_t> rows;  // sequence -> rows
  std::size_t pos = s.find('\n');            // skip the header
  while (pos != std::string_view::npos && pos + 1 < s.size()) {
    const std::size_t start = pos + 1;
    pos = s.find('\n', start);
    const std::string_view line = s.substr(start, (pos == std::string_view::npos ? s.size() : pos) - start);
    const std::string name(line.substr(0, line.find(',')));
    if (text::is_safe_name(name) && rows.size() < 8) ++rows[name];
  }
  Manifest m;
  m.source_kind = "kitti";
  m.image_mode = "reference";  // images need not be listed (and are not checked: see opts)
  for (const auto& [name, count] : rows) {
    SequenceInfo si;
    si.name = name;
    si.env = "kitti";
    si.source = "fuzz";
    si.image_root = (root / "images").string();
    si.frames = count;
    CameraModel cam;
    cam.fx = cam.fy = 200;
    cam.cx = 200;
    cam.cy = 100;
    cam.width = 400;
    cam.height = 200;
    cam.source = "fuzz";
    si.camera = cam;
    m.sequences.push_back(si);
  }
  m.files["frames.csv"] = {sha256_hex({d, n}), n};
  const std::string mj = manifest_json(m);
  put(root / "dataset.json", reinterpret_cast<const std::uint8_t*>(mj.data()), mj.size());
  ReadOptions opts;
  opts.verify_checksums = false;
  opts.check_images = false;
  expect_only_data_errors([&] { (void)read_dataset(root, opts); });
}

// (6b) KITTI calib_cam_to_cam.txt, as dgconvert reads it (camera 2, then 0).
inline void kitti_calib(const std::uint8_t* d, std::size_t n) {
  const fs::path f = scratch() / "calib_cam_to_cam.txt";
  put(f, d, n);
  expect_only_data_errors([&] { (void)convert::read_kitti_camera(f, 2); });
  expect_only_data_errors([&] { (void)convert::read_kitti_camera(f, 0); });
}

// (7) A predictions CSV.
inline void predictions(const std::uint8_t* d, std::size_t n) {
  const fs::path f = scratch() / "predictions.csv";
  put(f, d, n);
  expect_only_data_errors([&] { (void)metrics::read_predictions(f); });
}

}  // namespace dgkit::fuzz
