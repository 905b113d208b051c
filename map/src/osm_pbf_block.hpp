#pragma once
// One PBF PrimitiveBlock, decoded for the road reader (internal to src/osm_pbf*.cpp): the nodes'
// ids and locations, every way's id, the highway ways' five tags and node ids, the relations'
// members, and the order the block lists them in. What libosmium's PBF decoder produces for
// these, value for value (its coordinate arithmetic, its rules for members and ways with
// locations), without building object buffers or decoding tags nobody reads.
#include <osmium/osm/location.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "osm_handler.hpp"

namespace dgkit::map::detail {

struct PbfBlock {
  enum class Kind : std::uint8_t { kNodes, kWays, kRelations };
  struct Run {  // consecutive objects of one kind, [begin, end) of its vector
    Kind kind;
    std::size_t begin, end;
  };
  struct Road {                                // a way with a highway tag
    std::size_t way = 0;                       // index into ways
    std::size_t refs_begin = 0, refs_end = 0;  // into refs
    std::array<std::string, 5> tags;           // highway, lanes, width, oneway, junction
    std::array<bool, 5> has{};
  };
  std::vector<Run> runs;
  std::vector<std::pair<std::int64_t, osmium::Location>> nodes;
  std::vector<std::int64_t> ways;  // every way's id
  std::vector<Road> roads;
  std::vector<std::int64_t> refs;
  std::vector<std::int64_t> relations;
  std::vector<std::size_t> members_end;  // per relation, into members
  std::vector<Member> members;
  void clear();
};

// Decodes a PrimitiveBlock (inflated). Throws osmium::pbf_error with libosmium's messages for
// the errors it detects, and for any malformed protobuf.
void decode_block(std::string_view data, PbfBlock& out);

// Gives the block's objects to h in the block's order.
void replay(const PbfBlock& b, RoadHandler& h);

}  // namespace dgkit::map::detail
