#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "synthetic.hpp"

using namespace dgkit;
namespace fs = std::filesystem;

namespace {

Manifest manifest_for(const std::vector<Sequence>& seqs) {
  Manifest m;
  m.source_kind = "synthetic";
  m.origin = {49.0, 8.4, 100.0};
  m.image_width = 4;
  m.image_height = 2;
  for (const auto& s : seqs) m.sequences.push_back(s.info);
  m.qa.push_back({"a", "gap", 3, "a test finding"});
  m.provenance_json = R"({"command_line":["test"]})";
  return m;
}

// Writes a dataset whose images are small byte strings; returns its root.
fs::path write(const std::string& tag, const std::vector<Sequence>& seqs) {
  const fs::path root = test::temp_dir(tag);
  DatasetWriter w(root);
  for (const auto& s : seqs)
    for (const auto& f : s.frames) {
      const std::string bytes = "img " + f.image;
      w.put_file(f.image, {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
    }
  w.commit(manifest_for(seqs), seqs);
  return root;
}

std::string error_of(const fs::path& root) {
  try {
    read_dataset(root);
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Dataset, RoundTripIsBitExact) {
  std::vector<Sequence> seqs{test::make_sequence("a", "sunny", 30, 0.1, test::circle(7.3, 21.0)),
                             test::make_sequence("b", "rain", 5, 0.05, test::straight(2.0, 0.4))};
  seqs[0].frames[3].roll = 0.012345678901234567;
  seqs[0].frames[3].geo = {49.011212804408, 8.4228850417969, 112.83492279053};
  const fs::path root = write("roundtrip", seqs);
  const Dataset ds = read_dataset(root);
  ASSERT_EQ(ds.sequences.size(), 2u);
  EXPECT_EQ(ds.manifest.qa.size(), 1u);
  EXPECT_EQ(ds.manifest.sequences[1].env, "rain");
  for (std::size_t s = 0; s < 2; ++s) {
    ASSERT_EQ(ds.sequences[s].frames.size(), seqs[s].frames.size());
    for (std::size_t i = 0; i < seqs[s].frames.size(); ++i) {
      const Frame& a = seqs[s].frames[i];
      const Frame& b = ds.sequences[s].frames[i];
      EXPECT_EQ(a.t_ns, b.t_ns);
      EXPECT_EQ(a.p, b.p);
      EXPECT_EQ(a.v, b.v);
      EXPECT_EQ(a.yaw, b.yaw);
      EXPECT_EQ(a.roll, b.roll);
      EXPECT_EQ(a.geo.lat, b.geo.lat);
      EXPECT_EQ(a.geo.alt, b.geo.alt);
      EXPECT_EQ(a.image, b.image);
    }
  }
  // No temporaries left behind.
  for (const auto& e : fs::recursive_directory_iterator(root))
    EXPECT_FALSE(e.path().string().ends_with(kTempSuffix)) << e.path();
  fs::remove_all(root);
}

TEST(Dataset, PandasReadsFramesCsvWithoutDgkit) {
  const std::vector<Sequence> seqs{test::make_sequence("a", "sunny", 12, 0.1, test::straight(5.0, 1.0))};
  const fs::path root = write("pandas", seqs);
  const std::string script =
      "import pandas as pd, sys\n"
      "d = pd.read_csv(sys.argv[1])\n"
      "assert list(d.columns) == ['sequence','index','t_ns','x','y','z','roll','pitch','yaw','vx','vy',"
      "'vz','speed','lat','lon','alt','image','env'], list(d.columns)\n"
      "assert d['t_ns'].dtype == 'int64' and d['x'].dtype == 'float64'\n"
      "assert len(d) == 12 and (d['env'] == 'sunny').all()\n"
      "print(repr(float(d['x'][11])))\n";
  std::ofstream(root / "check.py") << script;
  const std::string cmd = "/usr/bin/python3 " + (root / "check.py").string() + " " + (root / kFramesName).string() +
                          " > " + (root / "out.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "python3-pandas must be installed (scripts/install-deps.sh)";
  const std::string out = read_file(root / "out.txt");
  EXPECT_EQ(std::stod(out), seqs[0].frames[11].p.x());
  fs::remove_all(root);
}

TEST(Dataset, ValidationNamesFileAndLine) {
  const auto check = [](const std::string& tag, auto&& mutate, const std::string& expected) {
    std::vector<Sequence> seqs{test::make_sequence("a", "sunny", 6, 0.1, test::straight(5.0, 0.0))};
    mutate(seqs);
    const fs::path root = write(tag, seqs);
    EXPECT_NE(error_of(root).find(expected), std::string::npos) << error_of(root);
    fs::remove_all(root);
  };
  check(
      "time", [](auto& s) { s[0].frames[4].t_ns = s[0].frames[3].t_ns; },
      "frames.csv' line 6: column 't_ns': time does not increase within sequence 'a'");
  check(
      "index", [](auto& s) { s[0].frames[2].index = 7; },
      "line 4: column 'index': expected 2 (contiguous from 0), got 7");
  check(
      "nan", [](auto& s) { s[0].frames[1].p.y() = std::nan(""); },
      "line 3: column 'y': expected a finite number, got 'nan'");
  check(
      "degrees", [](auto& s) { s[0].frames[1].yaw = 90.0; },
      "line 3: column 'yaw': angle outside [-pi, pi] (radians expected)");
  check(
      "latlon", [](auto& s) { s[0].frames[5].geo.lat = 123.0; }, "line 7: columns 'lat'/'lon': outside WGS84 range");
}

TEST(Dataset, RejectsPathsLeavingTheDataset) {
  std::vector<Sequence> seqs{test::make_sequence("a", "sunny", 3, 0.1, test::straight(5.0, 0.0))};
  const fs::path root = write("escape", seqs);
  // Hand-edit frames.csv to point outside, and fix its checksum so only the path check fires.
  std::string csv = read_file(root / kFramesName);
  csv.replace(csv.find("images/a/000001.png"), 19, "../outside/x.png");
  seqs[0].frames[1].image = "../outside/x.png";
  DatasetWriter w(root);
  w.adopt_existing("images/a/000000.png");
  w.adopt_existing("images/a/000002.png");
  Manifest m = manifest_for(seqs);
  w.commit(m, seqs);
  EXPECT_NE(error_of(root).find("line 3: column 'image': '../outside/x.png' must be a relative path"),
            std::string::npos)
      << error_of(root);

  // A listed file that is a symlink to outside the dataset.
  const fs::path root2 = write("symlink", {test::make_sequence("a", "sunny", 3, 0.1, test::straight(5.0, 0.0))});
  std::ofstream(root2.parent_path() / "secret.png") << "img images/a/000001.png";
  fs::remove(root2 / "images/a/000001.png");
  fs::create_symlink(root2.parent_path() / "secret.png", root2 / "images/a/000001.png");
  EXPECT_NE(error_of(root2).find("'images/a/000001.png' resolves outside the dataset"), std::string::npos)
      << error_of(root2);
  fs::remove_all(root);
  fs::remove_all(root2);
  fs::remove(root2.parent_path() / "secret.png");
}

TEST(Dataset, ManifestErrorsNameTheField) {
  const fs::path root = write("manifest", {test::make_sequence("a", "sunny", 3, 0.1, test::straight(5.0, 0.0))});
  std::string j = read_file(root / kManifestName);
  const auto bad = [&](const std::string& from, const std::string& to, const std::string& expected) {
    std::string k = j;
    const auto pos = k.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    k.replace(pos, from.size(), to);
    write_file_atomic(root / kManifestName, k);
    EXPECT_NE(error_of(root).find(expected), std::string::npos) << error_of(root);
  };
  bad("\"format_version\": 1", "\"format_version\": 2", "field '$.format_version': unsupported version 2");
  bad("\"env\": \"sunny\"", "\"env\": \"sun ny\"", "field '$.sequences[0].env': 'sun ny' is not a valid label");
  bad("\"type\": \"enu\"", "\"type\": \"utm\"", "field '$.frame.type': expected \"enu\" or \"kitti-mercator\"");
  bad("\"lat\": 49.0", "\"lat\": \"49\"", "field '$.frame.origin.lat': expected a number");
  bad("{", "[", "not valid JSON");
  fs::remove_all(root);
}

TEST(Dataset, WriterReplacesAtomically) {
  const fs::path root = test::temp_dir("atomic");
  write_file_atomic(root / "f.txt", std::string_view("first"));
  write_file_atomic(root / "f.txt", std::string_view("second"));
  EXPECT_EQ(read_file(root / "f.txt"), "second");
  std::ofstream(root / ("stale.png" + std::string(kTempSuffix))) << "partial";
  EXPECT_EQ(remove_stale_temporaries(root), 1u);
  EXPECT_THROW(write_file_atomic(root / "missing-dir" / "f.txt", std::string_view("x")), DataError);
  fs::remove_all(root);
}

// Only the temporaries of the named files go (written as <file>.<pid>-<thread>.dgkit-tmp).
TEST(Dataset, RemovesTheTemporariesOfGivenFilesOnly) {
  const fs::path root = test::temp_dir("stale_of");
  const std::string t(kTempSuffix);
  for (const char* n : {"a.png.12-345", "a.png.7-8", "b.png.12-345", "a.pngx.1-2", "a.png"})
    std::ofstream(root / (n + t)) << "partial";
  std::ofstream(root / "a.png") << "complete";
  EXPECT_EQ(remove_stale_temporaries_of({root / "a.png", root / "missing" / "c.png"}), 3u);
  EXPECT_TRUE(fs::exists(root / ("b.png.12-345" + t)));
  EXPECT_TRUE(fs::exists(root / ("a.pngx.1-2" + t)));
  EXPECT_TRUE(fs::exists(root / "a.png"));
  fs::remove_all(root);
}
