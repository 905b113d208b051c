// dgkit::rasterize — packed crop sets (--store packed): bit-identical to the PNG files, resume,
// shards and merge, validation of corrupt and truncated packs, and DataSource reading them.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/rasterize/batch.hpp"
#include "dgkit/rasterize/crop_pack.hpp"
#include "dgkit/rasterize/crop_set.hpp"
#include "dgkit/rasterize/surface.hpp"
#include "dgkit/sample/source.hpp"
#include "synthetic.hpp"

namespace dgkit::rasterize {
namespace {

namespace fs = std::filesystem;

struct PackedFixture : ::testing::Test {
  fs::path root;
  Dataset ds;
  RoadGraph g;
  std::unique_ptr<Scene> scene;
  BatchOptions bo;
  void SetUp() override {
    root = test::temp_dir("raster-packed");
    DatasetWriter w(root);
    Manifest m;
    m.source_kind = "synthetic";
    m.origin = {51.76, -1.26, 0};
    std::vector<Sequence> seqs{test::make_sequence("a", "x", 300, 0.1, test::straight(5, 0.3, -100, 0)),
                               test::make_sequence("b", "x", 9, 0.1, test::straight(5, 0.0, 0, 2))};
    const std::vector<std::uint8_t> image{0x89, 'P', 'N', 'G'};
    for (auto& s : seqs) {
      m.sequences.push_back(s.info);
      for (const auto& f : s.frames) w.put_file(f.image, image);
    }
    w.commit(m, seqs);
    ReadOptions ro;
    ro.check_images = false;
    ro.verify_checksums = false;
    ds = read_dataset(root, ro);
    const auto a = g.add_node({-300, 0}), b = g.add_node({300, 40});
    Way way;
    way.width_m = 8;
    way.nodes = {a, b};
    g.add_way(way);
    g.finalize();
    scene = std::make_unique<Scene>(build_road_surface(g));
    bo.crop.width = 96;
    bo.crop.height = 48;
    bo.route.source = RouteSource::kGraph;
  }
  void TearDown() override { fs::remove_all(root); }
  // Every frame's crop as the set holds it: the index row's PNG, or its pack record.
  std::map<std::string, std::vector<std::uint8_t>> crops(const std::string& name) {
    std::map<std::string, std::vector<std::uint8_t>> out;
    std::ifstream in(root / "routemaps" / name / "index.csv");
    std::string line;
    std::getline(in, line);
    std::map<std::string, PackIndex> packs;
    while (std::getline(in, line)) {
      const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
      const std::string key = line.substr(0, c2), image = line.substr(c2 + 1);
      if (fs::path(image).extension() == kPackExtension) {
        if (!packs.count(image)) packs.emplace(image, read_pack_index(root / image));
        const auto& p = packs.at(image);
        for (std::size_t r = 0; r < p.records.size(); ++r)
          if (p.records[r].frame == std::stoll(line.substr(c1 + 1, c2 - c1 - 1)))
            out[key] = read_pack_crop(p, r).pixels;
      } else {
        cv::Mat bgr = cv::imread((root / image).string(), cv::IMREAD_COLOR), rgb;
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        out[key].assign(rgb.data, rgb.data + rgb.total() * 3);
      }
    }
    return out;
  }
};

TEST_F(PackedFixture, PackedCropsAreThePngCropsBitForBit) {
  bo.name = "png";
  run_batch(ds, g, *scene, bo, {{"test", 1}});
  bo.name = "packed";
  bo.store = CropStore::kPacked;
  const auto rep = run_batch(ds, g, *scene, bo, {{"test", 1}});
  EXPECT_EQ(rep.written, 309);
  EXPECT_TRUE(fs::exists(root / "routemaps/packed/a/000256.dgcrops"));  // 256 crops a pack
  const auto want = crops("png"), got = crops("packed");
  ASSERT_EQ(got.size(), 309u);
  EXPECT_EQ(got, want);
  const auto sets = validate_crop_sets(ds, true);
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].store, "packed");
  EXPECT_EQ(sets[0].packs, 3);
  // dgtrain's and the Python module's reader: the same planes from both sets.
  const auto planes = [&](const std::string& set) {
    sample::SourceOptions so;
    so.routemaps = set;
    so.camera = false;
    so.width = 96;
    so.height = 48;
    sample::DataSource src(std::make_shared<const Dataset>(ds), so, true);
    std::vector<std::uint8_t> all, one(src.image_bytes());
    for (std::size_t i = 0; i < src.samples().size(); ++i) {
      src.load_planes(i, one.data());
      all.insert(all.end(), one.begin(), one.end());
    }
    return all;
  };
  EXPECT_EQ(planes("packed"), planes("png"));
}

TEST_F(PackedFixture, ShardsMergeAndResumeAfterALostPack) {
  bo.store = CropStore::kPacked;
  for (int k = 0; k < 2; ++k) {
    bo.shard_index = k;
    bo.shard_count = 2;
    run_batch(ds, g, *scene, bo, {{"test", 1}});
  }
  EXPECT_TRUE(fs::exists(root / "routemaps/default/a/000000.dgcrops"));  // shard 0: even frames
  EXPECT_TRUE(fs::exists(root / "routemaps/default/a/000001.dgcrops"));  // shard 1: odd frames
  merge_shards(ds, "default");
  const auto merged = crops("default");
  EXPECT_EQ(merged.size(), 309u);
  EXPECT_EQ(validate_crop_sets(ds, true).at(0).packs, 4);  // per shard: a's 150 frames, b's 4 or 5
  // A kill loses at most the packs being written: remove one, leave a temporary; a run
  // without --shard renders only those frames again, byte-identical.
  const fs::path lost = root / "routemaps/default/a/000001.dgcrops";
  fs::remove(lost);
  write_file_atomic(fs::path(lost.string() + ".123-4.dgkit-tmp"), std::string("half"));
  bo.shard_index = 0;
  bo.shard_count = 1;
  const auto rep = run_batch(ds, g, *scene, bo, {{"test", 1}});
  EXPECT_EQ(rep.written, 150);  // the odd frames of a
  EXPECT_EQ(rep.kept, 309 - 150);
  EXPECT_FALSE(fs::exists(lost.string() + ".123-4.dgkit-tmp"));
  EXPECT_EQ(crops("default"), merged);
  // A PNG run into the packed set is refused.
  bo.store = CropStore::kPng;
  EXPECT_THROW(run_batch(ds, g, *scene, bo, {{"test", 1}}), UsageError);
}

TEST_F(PackedFixture, ValidateNamesTheCorruptRecordAndTheTruncatedFile) {
  bo.store = CropStore::kPacked;
  run_batch(ds, g, *scene, bo, {{"test", 1}});
  const fs::path pack = root / "routemaps/default/b/000000.dgcrops";
  std::string bytes = read_file(pack);
  const PackIndex p = read_pack_index(pack);
  bytes[p.records[3].offset + 2] ^= 0x5a;
  write_file_atomic(pack, bytes);
  try {
    validate_crop_sets(ds, true);
    FAIL() << "corruption not found";
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), pack.string());
    EXPECT_NE(std::string(e.what()).find("record 3 (frame 3): CRC-32 mismatch"), std::string::npos) << e.what();
  }
  write_file_atomic(pack, std::string_view(bytes).substr(0, bytes.size() - 10));
  try {
    validate_crop_sets(ds, false);
    FAIL() << "truncation not found";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dgkit::rasterize
