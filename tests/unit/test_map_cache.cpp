// dgkit::map — the parsed road graph cache: a hit equals a fresh read bit for bit in
// any frame; a corrupt, truncated, foreign or unwritable cache file is ignored, never an error.
#include <gtest/gtest.h>

#include <fstream>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/map/cache.hpp"
#include "dgkit/map/load.hpp"
#include "synthetic.hpp"

namespace dgkit::map {
namespace {

namespace fs = std::filesystem;
const fs::path kOxford = fs::path(DGKIT_SAMPLES_DIR) / "osm/oxford.osm.bz2";
const LocalFrame kFrame(FrameKind::kEnuWgs84, {51.7598, -1.2617, 60.0});

void expect_same_graph(const RoadGraph& a, const RoadGraph& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    ASSERT_EQ(a.nodes[i].x, b.nodes[i].x) << i;  // bit for bit
    ASSERT_EQ(a.nodes[i].y, b.nodes[i].y) << i;
  }
  EXPECT_EQ(a.node_ids, b.node_ids);
  ASSERT_EQ(a.ways.size(), b.ways.size());
  for (std::size_t i = 0; i < a.ways.size(); ++i) {
    EXPECT_EQ(a.ways[i].osm_id, b.ways[i].osm_id);
    EXPECT_EQ(a.ways[i].nodes, b.ways[i].nodes);
    EXPECT_EQ(a.ways[i].width_m, b.ways[i].width_m);
    EXPECT_EQ(a.ways[i].direction, b.ways[i].direction);
    EXPECT_EQ(a.ways[i].cls, b.ways[i].cls);
    EXPECT_EQ(a.ways[i].lanes, b.ways[i].lanes);
  }
  EXPECT_EQ(a.edges.size(), b.edges.size());
  EXPECT_TRUE(a.stats == b.stats);
}

TEST(MapCache, HitEqualsAFreshReadInAnyFrame) {
  const auto dir = test::temp_dir("map-cache");
  const fs::path map = dir / "oxford.osm.bz2";
  fs::copy_file(kOxford, map);
  const fs::path cache = default_map_cache(map);
  EXPECT_EQ(cache.filename(), "oxford.osm.bz2.dgkit-graph");
  MapCacheReport rep;
  const RoadGraph first = read_map_cached(map, kFrame, {}, cache, rep);
  EXPECT_FALSE(rep.hit);
  EXPECT_TRUE(rep.written) << rep.note;
  EXPECT_TRUE(rep.note.empty()) << rep.note;
  expect_same_graph(first, read_osm(map, kFrame));
  const LocalFrame other(FrameKind::kEnuWgs84, {51.75, -1.25, 10.0});
  const RoadGraph hit = read_map_cached(map, other, {}, cache, rep);
  EXPECT_TRUE(rep.hit);
  EXPECT_FALSE(rep.written);
  expect_same_graph(hit, read_osm(map, other));
  fs::remove_all(dir);
}

// The file holds MapStats field by field, not its raw bytes: the same map and options give the
// same cache file, byte for byte (the padding of the struct is never written).
TEST(MapCache, TheSameMapGivesTheSameFile) {
  const auto dir = test::temp_dir("map-cache-bytes");
  MapCacheReport rep;
  for (const char* name : {"a.bin", "b.bin"}) {
    (void)read_map_cached(kOxford, kFrame, {}, dir / name, rep);
    ASSERT_TRUE(rep.written) << rep.note;
  }
  EXPECT_EQ(read_file(dir / "a.bin"), read_file(dir / "b.bin"));
  fs::remove_all(dir);
}

TEST(MapCache, CorruptTruncatedOrForeignFilesAreIgnoredAndRewritten) {
  const auto dir = test::temp_dir("map-cache-bad");
  const fs::path map = dir / "oxford.osm.bz2", cache = dir / "graph.bin";
  fs::copy_file(kOxford, map);
  MapCacheReport rep;
  const RoadGraph want = read_map_cached(map, kFrame, {}, cache, rep);
  const std::string good = read_file(cache);
  const auto check_ignored = [&](const std::string& bytes, const std::string& why, const MapOptions& mo = {}) {
    write_file_atomic(cache, bytes);
    const RoadGraph g = read_map_cached(map, kFrame, mo, cache, rep);
    EXPECT_FALSE(rep.hit) << why;
    EXPECT_TRUE(rep.written) << why;
    EXPECT_NE(rep.note.find(why), std::string::npos) << rep.note;
    expect_same_graph(g, want);
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x5a;
  check_ignored(flipped, "corrupt");
  check_ignored(good.substr(0, good.size() / 3), "corrupt");
  check_ignored("", "not a dgkit graph cache");
  check_ignored("dgkit-graph\n" + std::string(100, 'x'), "corrupt");
  check_ignored(good, "other map options",
                MapOptions{.strict = true, .file_frame = false, .opendrive_step_m = 0.5, .region = {}});
  // The file of another map (here: a tiny one) under this map's name.
  const fs::path tiny = dir / "tiny.osm";
  write_file_atomic(tiny, std::string(R"(<?xml version="1.0"?><osm version="0.6">
<node id="1" lat="51.76" lon="-1.26"/><node id="2" lat="51.761" lon="-1.26"/>
<way id="10"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/></way></osm>)"));
  (void)read_map_cached(tiny, kFrame, {}, dir / "tiny.bin", rep);
  ASSERT_TRUE(rep.written);
  check_ignored(read_file(dir / "tiny.bin"), "another version of the map");
  // An unwritable cache location (under a file): the graph is read all the same.
  const RoadGraph g = read_map_cached(map, kFrame, {}, map / "x.bin", rep);
  EXPECT_FALSE(rep.written);
  EXPECT_NE(rep.note.find("not written"), std::string::npos) << rep.note;
  expect_same_graph(g, want);
  fs::remove_all(dir);
}

// map::load_map, what every tool and the Python module read maps with: the cache is asked for
// by one spelling; an empty name is an option error of map_cache (each front end names its own
// flag or keyword for it); an OpenDRIVE map is read fresh, with no cache file and nothing to say.
TEST(MapCache, LoadMapSpellsTheCacheOnce) {
  const auto dir = test::temp_dir("map-cache-load");
  MapLoad how{kOxford, {}, ""};
  try {
    (void)load_map(how, kFrame);
    ADD_FAILURE() << "an empty cache name was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "map_cache");
  }
  how.cache = (dir / "oxford.bin").string();
  const LoadedMap first = load_map(how, kFrame);
  EXPECT_TRUE(first.cache_note.empty()) << first.cache_note;
  EXPECT_TRUE(fs::is_regular_file(dir / "oxford.bin"));
  expect_same_graph(load_map(how, kFrame).graph, first.graph);
  const fs::path town = fs::path(DGKIT_SOURCE_DIR) / "tests/fixtures/opendrive/junction.xodr";
  const LoadedMap odr = load_map({town, {}, (dir / "town.bin").string()}, kFrame);
  EXPECT_TRUE(odr.cache_note.empty()) << odr.cache_note;
  EXPECT_FALSE(fs::exists(dir / "town.bin"));
  EXPECT_GT(odr.graph.ways.size(), 0u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dgkit::map
