// Inputs the fuzzers (fuzz/) once crashed on, kept in tests/fixtures/fuzz/<target>/ and fed to
// the same entry points: each may only throw DataError or UsageError (swallowed by the entry
// point), so any other exception fails here; run under the asan preset for memory errors.
// (dgtrain config inputs: test_train_fuzz_regressions.cpp, in the torch-linked binary.)
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../../fuzz/fuzz_targets_more.hpp"

namespace fs = std::filesystem;

namespace {

using Entry = void (*)(const std::uint8_t*, std::size_t);

// Runs every file of tests/fixtures/fuzz/<target>/; returns how many.
int replay(const std::string& target, Entry entry) {
  const fs::path dir = fs::path(DGKIT_SOURCE_DIR) / "tests/fixtures/fuzz" / target;
  if (!fs::is_directory(dir)) return 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(f.string());
    EXPECT_NO_THROW(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  }
  return static_cast<int>(files.size());
}

}  // namespace

TEST(FuzzRegressions, OxtsLine) { replay("oxts_line", dgkit::fuzz::oxts_line); }
TEST(FuzzRegressions, KittiTimestamps) { replay("kitti_timestamps", dgkit::fuzz::kitti_timestamps); }
TEST(FuzzRegressions, RobotCar) { replay("robotcar", dgkit::fuzz::robotcar); }
TEST(FuzzRegressions, CarlaJson) { replay("carla_json", dgkit::fuzz::carla_json); }
TEST(FuzzRegressions, CarlaRecorder) { replay("carla_recorder", dgkit::fuzz::carla_recorder); }
TEST(FuzzRegressions, Manifest) { replay("manifest", dgkit::fuzz::manifest); }
TEST(FuzzRegressions, Dataset) { replay("dataset", dgkit::fuzz::dataset); }
TEST(FuzzRegressions, Predictions) { replay("predictions", dgkit::fuzz::predictions); }
TEST(FuzzRegressions, KittiCalib) { replay("kitti_calib", dgkit::fuzz::kitti_calib); }
TEST(FuzzRegressions, Osm) { replay("osm", dgkit::fuzz::osm); }
TEST(FuzzRegressions, TrajTum) { replay("traj_tum", dgkit::fuzz::traj_tum); }
TEST(FuzzRegressions, TrajKitti) { replay("traj_kitti", dgkit::fuzz::traj_kitti); }

// Stamps whose nanoseconds overflow an int64 are rejected where they are parsed (signed
// overflow, UB, further on before).
TEST(FuzzRegressions, StampsBeyondInt64Nanoseconds) {
  std::int64_t ns = 0;
  EXPECT_FALSE(dgkit::text::parse_datetime_ns("2263-01-01 00:00:00", ns));
  EXPECT_FALSE(dgkit::text::parse_datetime_ns("1677-01-01 00:00:00", ns));
  ASSERT_TRUE(dgkit::text::parse_datetime_ns("2262-04-11 23:47:16.854775807", ns));
  EXPECT_EQ(ns, INT64_MAX);
  ASSERT_TRUE(dgkit::text::parse_datetime_ns("2011-09-26 13:02:25.964389445", ns));
  EXPECT_EQ(ns, 1317042145964389445);
  EXPECT_THROW(dgkit::convert::read_robotcar_ins(fs::path(DGKIT_SOURCE_DIR) /
                                                 "tests/fixtures/fuzz/robotcar/ins_stamp_overflows_ns.csv"),
               dgkit::DataError);
}
