// Inputs the fuzzers (fuzz/) once crashed on, kept in tests/fixtures/fuzz/<target>/, and each
// target's seed corpus (fuzz/corpus/<target>/: valid inputs of the format), fed to the same entry
// points: each may only throw DataError or UsageError (swallowed by the entry point), so any
// other exception fails here; run under the asan preset for memory errors. Every target replays
// at least one file (a target with neither folder fails).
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

// The files of tests/fixtures/fuzz/<target>/ and fuzz/corpus/<target>/, sorted.
std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> files;
  for (const char* root : {"tests/fixtures/fuzz", "fuzz/corpus"}) {
    const fs::path dir = fs::path(DGKIT_SOURCE_DIR) / root / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Runs every input of the target; returns how many.
int replay(const std::string& target, Entry entry) {
  const std::vector<fs::path> files = inputs(target);
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(f.string());
    EXPECT_NO_THROW(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  }
  return static_cast<int>(files.size());
}

}  // namespace

TEST(FuzzRegressions, OxtsLine) { EXPECT_GT(replay("oxts_line", dgkit::fuzz::oxts_line), 0); }
TEST(FuzzRegressions, KittiTimestamps) { EXPECT_GT(replay("kitti_timestamps", dgkit::fuzz::kitti_timestamps), 0); }
TEST(FuzzRegressions, RobotCar) { EXPECT_GT(replay("robotcar", dgkit::fuzz::robotcar), 0); }
TEST(FuzzRegressions, CarlaJson) { EXPECT_GT(replay("carla_json", dgkit::fuzz::carla_json), 0); }
TEST(FuzzRegressions, CarlaRecorder) { EXPECT_GT(replay("carla_recorder", dgkit::fuzz::carla_recorder), 0); }
TEST(FuzzRegressions, Manifest) { EXPECT_GT(replay("manifest", dgkit::fuzz::manifest), 0); }
TEST(FuzzRegressions, Dataset) { EXPECT_GT(replay("dataset", dgkit::fuzz::dataset), 0); }
TEST(FuzzRegressions, Predictions) { EXPECT_GT(replay("predictions", dgkit::fuzz::predictions), 0); }
TEST(FuzzRegressions, KittiCalib) { EXPECT_GT(replay("kitti_calib", dgkit::fuzz::kitti_calib), 0); }
TEST(FuzzRegressions, Osm) { EXPECT_GT(replay("osm", dgkit::fuzz::osm), 0); }
TEST(FuzzRegressions, OsmPbf) { EXPECT_GT(replay("osm_pbf", dgkit::fuzz::osm_pbf), 0); }
TEST(FuzzRegressions, TrajTum) { EXPECT_GT(replay("traj_tum", dgkit::fuzz::traj_tum), 0); }
TEST(FuzzRegressions, TrajKitti) { EXPECT_GT(replay("traj_kitti", dgkit::fuzz::traj_kitti), 0); }
TEST(FuzzRegressions, FrameTags) { EXPECT_GT(replay("frame_tags", dgkit::fuzz::frame_tags), 0); }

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
