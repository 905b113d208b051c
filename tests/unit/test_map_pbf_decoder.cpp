// The road reader's own PBF decoder (map/src/osm_pbf*.cpp) against libosmium's reader on the same
// files: the same OsmRoads, value for value (every latitude and longitude bit for bit, every way,
// every count of MapStats), over the encodings libosmium's writer makes (dense and plain nodes,
// zlib, lz4 and uncompressed blobs, locations on ways), files whose node ids are out of order,
// and broken files (errors naming the file and the blob).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>
#include <string>
#include <vector>

#include "dgkit/core/error.hpp"
#include "osm_roads.hpp"
#include "synthetic.hpp"

namespace dgkit::map {
namespace {

namespace fs = std::filesystem;

const fs::path kOxford = fs::path(DGKIT_SAMPLES_DIR) / "osm" / "oxford.osm.bz2";
const fs::path kFixtures = fs::path(DGKIT_SOURCE_DIR) / "tests" / "fixtures" / "osm";

// in re-encoded by libosmium's PBF writer with the given output options ("pbf_dense_nodes=false",
// "pbf_compression=none", "locations_on_ways=true", ...).
fs::path to_pbf(const fs::path& in, const fs::path& out, const std::vector<std::string>& options = {}) {
  osmium::io::Reader reader(in.string());
  osmium::io::Header header = reader.header();
  osmium::io::File file(out.string(), "pbf");
  for (const auto& o : options) {
    const auto eq = o.find('=');
    file.set(o.substr(0, eq), o.substr(eq + 1));
  }
  osmium::io::Writer writer(file, header, osmium::io::overwrite::allow);
  while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
  writer.close();
  reader.close();
  return out;
}

void expect_same_roads(const OsmRoads& a, const OsmRoads& b) {
  EXPECT_TRUE(a.stats == b.stats);
  EXPECT_EQ(a.stats.nodes, b.stats.nodes);
  EXPECT_EQ(a.stats.ways, b.stats.ways);
  EXPECT_EQ(a.stats.relation_members_missing, b.stats.relation_members_missing);
  EXPECT_EQ(a.lat, b.lat);  // exact: the same 1e-7 degree integers
  EXPECT_EQ(a.lon, b.lon);
  EXPECT_EQ(a.node_ids, b.node_ids);
  ASSERT_EQ(a.ways.size(), b.ways.size());
  for (std::size_t i = 0; i < a.ways.size(); ++i) {
    SCOPED_TRACE("way " + std::to_string(i));
    EXPECT_EQ(a.ways[i].osm_id, b.ways[i].osm_id);
    EXPECT_EQ(a.ways[i].cls, b.ways[i].cls);
    EXPECT_EQ(a.ways[i].lanes, b.ways[i].lanes);
    EXPECT_EQ(a.ways[i].width_m, b.ways[i].width_m);
    EXPECT_EQ(a.ways[i].direction, b.ways[i].direction);
    EXPECT_EQ(a.ways[i].nodes, b.ways[i].nodes);
  }
}

void expect_decoders_agree(const fs::path& pbf, const MapOptions& opts = {}) {
  SCOPED_TRACE(pbf.string());
  const OsmRoads ours = read_osm_roads(pbf, opts);
  const OsmRoads theirs = read_osm_roads_with_libosmium(pbf, opts);
  EXPECT_GT(theirs.stats.nodes, 0);
  expect_same_roads(ours, theirs);
}

TEST(MapPbfDecoder, EveryEncodingOfLibosmiumsWriterGivesLibosmiumsRoads) {
  const auto dir = test::temp_dir("map-pbf-decoder");
  const std::vector<std::vector<std::string>> encodings{
      {}, {"pbf_dense_nodes=false"}, {"pbf_compression=none"}, {"locations_on_ways=true"}, {"add_metadata=true"}};
  for (std::size_t e = 0; e < encodings.size(); ++e) {
    for (const fs::path& src :
         {kOxford, kFixtures / "small.osm", kFixtures / "areas.osm", kFixtures / "missing_node.osm",
          kFixtures / "lanelet2_mapping_example_karlsruhe.osm.bz2"}) {
      const auto pbf =
          to_pbf(src, dir / (std::to_string(e) + "-" + src.stem().stem().string() + ".osm.pbf"), encodings[e]);
      EXPECT_NO_FATAL_FAILURE(expect_decoders_agree(pbf));
    }
  }
}

TEST(MapPbfDecoder, AMissingNodeIsCountedAndStrictRefusesItAsLibosmiumDoes) {
  const auto dir = test::temp_dir("map-pbf-decoder-cut");
  const auto pbf = to_pbf(kFixtures / "missing_node.osm", dir / "cut.osm.pbf");
  const OsmRoads ours = read_osm_roads(pbf, {});
  EXPECT_EQ(ours.stats.missing_node_refs, 1);
  EXPECT_EQ(ours.stats.first_missing_way, 20);
  EXPECT_EQ(ours.stats.first_missing_node, 99);
  MapOptions strict;
  strict.strict = true;
  EXPECT_THROW((void)read_osm_roads(pbf, strict), DataError);
}

// Two extracts written one after the other, object kind by object kind (every node of both,
// then every way, then every relation): the second's node ids start below the first's last, so
// the node index sorts and merges, and the relation members are looked up as they are read.
TEST(MapPbfDecoder, NodesOutOfIdOrderGiveTheSameRoads) {
  const auto dir = test::temp_dir("map-pbf-decoder-order");
  const auto out = dir / "unsorted.osm.pbf";
  osmium::io::Header header;
  osmium::io::Writer writer(out.string(), header, osmium::io::overwrite::allow);
  for (const auto kind :
       {osmium::osm_entity_bits::node, osmium::osm_entity_bits::way, osmium::osm_entity_bits::relation})
    for (const fs::path& src : {kOxford, kFixtures / "small.osm"}) {
      osmium::io::Reader reader(src.string(), kind);
      while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
      reader.close();
    }
  writer.close();
  EXPECT_NO_FATAL_FAILURE(expect_decoders_agree(out));
}

// The same extracts concatenated whole: the second's nodes and ways follow the first's
// relations, whose members the PBF decoder looks for again once the file is read.
TEST(MapPbfDecoder, NodesAfterRelationsGiveTheSameRoads) {
  const auto dir = test::temp_dir("map-pbf-decoder-late");
  const auto out = dir / "concatenated.osm.pbf";
  osmium::io::Header header;
  osmium::io::Writer writer(out.string(), header, osmium::io::overwrite::allow);
  for (const fs::path& src : {kOxford, kFixtures / "small.osm"}) {
    osmium::io::Reader reader(src.string());
    while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
    reader.close();
  }
  writer.close();
  EXPECT_NO_FATAL_FAILURE(expect_decoders_agree(out));
}

TEST(MapPbfDecoder, Lz4BlobsGiveLibosmiumsRoads) {
  const auto dir = test::temp_dir("map-pbf-decoder-lz4");
  const auto pbf = to_pbf(kOxford, dir / "lz4.osm.pbf", {"pbf_compression=lz4"});
  EXPECT_NO_FATAL_FAILURE(expect_decoders_agree(pbf));
}

std::string read_error(const fs::path& pbf) {
  try {
    (void)read_osm_roads(pbf, {});
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

TEST(MapPbfDecoder, BrokenFilesAreDataErrorsNamingTheFileAndTheBlob) {
  const auto dir = test::temp_dir("map-pbf-decoder-broken");
  const auto good = to_pbf(kOxford, dir / "good.osm.pbf");
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto write = [&](const std::string& name, const std::string& content) {
    const auto p = dir / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  };
  // Cut inside the last blob: libosmium's "unexpected EOF", before anything is read.
  const std::string truncated = read_error(write("truncated.osm.pbf", bytes.substr(0, bytes.size() - 100)));
  EXPECT_NE(truncated.find("truncated.osm.pbf"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("OSM PBF: PBF error: unexpected EOF"), std::string::npos) << truncated;
  // Garbage in the last data blob's compressed bytes: that blob, by number and offset.
  std::string corrupt = bytes;
  for (std::size_t i = corrupt.size() - 400; i < corrupt.size() - 300; ++i) corrupt[i] = static_cast<char>(0x5a);
  const std::string bad = read_error(write("corrupt.osm.pbf", corrupt));
  EXPECT_NE(bad.find("corrupt.osm.pbf"), std::string::npos) << bad;
  EXPECT_NE(bad.find("OSM PBF: PBF error: blob 4 (byte "), std::string::npos) << bad;
  EXPECT_NE(bad.find("failed to uncompress data"), std::string::npos) << bad;
  // A header length beyond libosmium's limit.
  const std::string huge = read_error(write("huge.osm.pbf", std::string("\x7f\x00\x00\x00", 4) + bytes));
  EXPECT_NE(huge.find("invalid BlobHeader size"), std::string::npos) << huge;
}

}  // namespace
}  // namespace dgkit::map
