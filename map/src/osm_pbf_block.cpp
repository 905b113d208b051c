// decode_block and replay (osm_pbf_block.hpp). Field numbers are those of OSM's osmformat.proto
// (libosmium's protobuf_tags.hpp names them); the arithmetic and the checks are libosmium's
// PBFPrimitiveBlockDecoder's for the same fields, so both decoders give the same values.
#include "osm_pbf_block.hpp"

#include <osmium/io/error.hpp>
#include <osmium/io/detail/pbf.hpp>
#include <osmium/osm/types.hpp>
#include <protozero/exception.hpp>
#include <protozero/pbf_reader.hpp>

#include <limits>
#include <stdexcept>

namespace dgkit::map::detail {

namespace {

using protozero::pbf_reader;

constexpr std::int64_t kResolutionConvert = 100;  // PBF nanodegrees -> osmium's 1e-7 degrees
constexpr std::array<std::string_view, 5> kKeys{"highway", "lanes", "width", "oneway", "junction"};

// What a block's header fields give every coordinate and tag.
struct BlockContext {
  std::vector<std::string_view> strings;
  std::vector<std::int8_t> key_code;  // per string: its index in kKeys, or -1
  std::int64_t lat_offset = 0, lon_offset = 0;
  std::int32_t granularity = 100;

  // libosmium's convert_pbf_lat/lon, in wrapping arithmetic (malformed input must not be
  // undefined behaviour; valid input gives the same values).
  std::int32_t coordinate(std::int64_t c, std::int64_t offset) const {
    const auto v = static_cast<std::int64_t>(static_cast<std::uint64_t>(c) *
                                                 static_cast<std::uint64_t>(std::int64_t{granularity}) +
                                             static_cast<std::uint64_t>(offset));
    return static_cast<std::int32_t>(v / kResolutionConvert);
  }
  osmium::Location location(std::int64_t lon, std::int64_t lat) const {
    return osmium::Location{coordinate(lon, lon_offset), coordinate(lat, lat_offset)};
  }
  std::int8_t code(std::uint32_t index) const {
    if (index >= strings.size()) throw osmium::pbf_error{"string id out of range"};
    return key_code[index];
  }
};

// Delta decoding as libosmium's DeltaDecode, wrapping instead of overflowing.
struct Delta {
  std::int64_t value = 0;
  std::int64_t update(std::int64_t d) {
    value = static_cast<std::int64_t>(static_cast<std::uint64_t>(value) + static_cast<std::uint64_t>(d));
    return value;
  }
};

void read_string_table(pbf_reader table, BlockContext& c) {
  if (!c.strings.empty()) throw osmium::pbf_error{"more than one stringtable in pbf file"};
  while (table.next(1)) {
    const auto v = table.get_view();
    if (v.size() > osmium::max_osm_string_length)
      throw osmium::pbf_error{"overlong string (" + std::string(v.data(), 20) + "...) in string table"};
    const std::string_view s(v.data(), v.size());
    std::int8_t code = -1;
    for (std::size_t k = 0; k < kKeys.size(); ++k)
      if (s == kKeys[k]) code = static_cast<std::int8_t>(k);
    c.strings.push_back(s);
    c.key_code.push_back(code);
  }
}

BlockContext read_context(std::string_view data) {
  BlockContext c;
  pbf_reader block(data.data(), data.size());
  while (block.next()) {
    switch (block.tag_and_type()) {
      case protozero::tag_and_type(1, protozero::pbf_wire_type::length_delimited):
        read_string_table(block.get_message(), c);
        break;
      case protozero::tag_and_type(17, protozero::pbf_wire_type::varint): c.granularity = block.get_int32(); break;
      case protozero::tag_and_type(19, protozero::pbf_wire_type::varint): c.lat_offset = block.get_int64(); break;
      case protozero::tag_and_type(20, protozero::pbf_wire_type::varint): c.lon_offset = block.get_int64(); break;
      default: block.skip();
    }
  }
  return c;
}

class Decoder {
 public:
  Decoder(const BlockContext& c, PbfBlock& out) : c_(c), out_(out) {}

  void group(pbf_reader g) {
    while (g.next()) {
      switch (g.tag_and_type()) {
        case protozero::tag_and_type(1, protozero::pbf_wire_type::length_delimited): node(g.get_message()); break;
        case protozero::tag_and_type(2, protozero::pbf_wire_type::length_delimited): dense(g.get_message()); break;
        case protozero::tag_and_type(3, protozero::pbf_wire_type::length_delimited): way(g.get_message()); break;
        case protozero::tag_and_type(4, protozero::pbf_wire_type::length_delimited): relation(g.get_message()); break;
        default: g.skip();
      }
    }
  }

 private:
  const BlockContext& c_;
  PbfBlock& out_;

  // Extends the last run (or opens one) of kind up to end, the size of its vector now.
  void add_to_run(PbfBlock::Kind kind, std::size_t begin, std::size_t end) {
    if (begin == end) return;
    if (out_.runs.empty() || out_.runs.back().kind != kind) out_.runs.push_back({kind, begin, begin});
    out_.runs.back().end = end;
  }

  void node(pbf_reader n) {
    std::int64_t id = 0;
    std::int64_t lon = std::numeric_limits<std::int64_t>::max(), lat = lon;
    while (n.next()) {
      switch (n.tag_and_type()) {
        case protozero::tag_and_type(1, protozero::pbf_wire_type::varint): id = n.get_sint64(); break;
        case protozero::tag_and_type(8, protozero::pbf_wire_type::varint): lat = n.get_sint64(); break;
        case protozero::tag_and_type(9, protozero::pbf_wire_type::varint): lon = n.get_sint64(); break;
        default: n.skip();
      }
    }
    if (lon == std::numeric_limits<std::int64_t>::max() || lat == std::numeric_limits<std::int64_t>::max())
      throw osmium::pbf_error{"illegal coordinate format"};
    out_.nodes.emplace_back(id, c_.location(lon, lat));
    add_to_run(PbfBlock::Kind::kNodes, out_.nodes.size() - 1, out_.nodes.size());
  }

  void dense(pbf_reader d) {
    protozero::iterator_range<pbf_reader::const_sint64_iterator> ids, lats, lons;
    while (d.next()) {
      switch (d.tag_and_type()) {
        case protozero::tag_and_type(1, protozero::pbf_wire_type::length_delimited): ids = d.get_packed_sint64(); break;
        case protozero::tag_and_type(8, protozero::pbf_wire_type::length_delimited):
          lats = d.get_packed_sint64();
          break;
        case protozero::tag_and_type(9, protozero::pbf_wire_type::length_delimited):
          lons = d.get_packed_sint64();
          break;
        default: d.skip();  // tags (no node tag is read), metadata
      }
    }
    Delta id, lat, lon;
    auto la = lats.begin(), lo = lons.begin();
    const std::size_t begin = out_.nodes.size();
    for (auto i = ids.begin(); i != ids.end(); ++i, ++la, ++lo) {
      if (la == lats.end() || lo == lons.end()) throw osmium::pbf_error{"PBF format error"};
      const std::int64_t x = lon.update(*lo), y = lat.update(*la);
      out_.nodes.emplace_back(id.update(*i), c_.location(x, y));
    }
    add_to_run(PbfBlock::Kind::kNodes, begin, out_.nodes.size());  // one run for the group
  }

  // libosmium's build_tag_list: pairs while both lists last; the first of each key wins.
  template <class Range>
  bool road_tags(Range keys, Range vals, PbfBlock::Road& r) const {
    auto k = keys.begin(), v = vals.begin();
    for (; k != keys.end() && v != vals.end(); ++k, ++v) {
      const std::int8_t code = c_.code(*k);
      c_.code(*v);  // the value's string id, range-checked as libosmium does
      if (code < 0 || r.has[code]) continue;
      r.has[code] = true;
      r.tags[code] = std::string(c_.strings[*v]);
    }
    return r.has[0];
  }

  void way(pbf_reader w) {
    std::int64_t id = 0;
    protozero::iterator_range<pbf_reader::const_uint32_iterator> keys, vals;
    protozero::iterator_range<pbf_reader::const_sint64_iterator> refs, lats, lons;
    while (w.next()) {
      switch (w.tag_and_type()) {
        case protozero::tag_and_type(1, protozero::pbf_wire_type::varint): id = w.get_int64(); break;
        case protozero::tag_and_type(2, protozero::pbf_wire_type::length_delimited):
          keys = w.get_packed_uint32();
          break;
        case protozero::tag_and_type(3, protozero::pbf_wire_type::length_delimited):
          vals = w.get_packed_uint32();
          break;
        case protozero::tag_and_type(8, protozero::pbf_wire_type::length_delimited):
          refs = w.get_packed_sint64();
          break;
        case protozero::tag_and_type(9, protozero::pbf_wire_type::length_delimited):
          lats = w.get_packed_sint64();
          break;
        case protozero::tag_and_type(10, protozero::pbf_wire_type::length_delimited):
          lons = w.get_packed_sint64();
          break;
        default: w.skip();
      }
    }
    out_.ways.push_back(id);
    add_to_run(PbfBlock::Kind::kWays, out_.ways.size() - 1, out_.ways.size());
    PbfBlock::Road r;
    if (!road_tags(keys, vals, r)) return;
    r.way = out_.ways.size() - 1;
    r.refs_begin = out_.refs.size();
    // With locations on the ways, libosmium keeps the refs while refs, lats and lons all last.
    std::size_t n = std::numeric_limits<std::size_t>::max();
    if (!lats.empty()) n = std::min(lats.size(), lons.size());
    Delta ref;
    for (auto i = refs.begin(); i != refs.end() && n > 0; ++i, --n) out_.refs.push_back(ref.update(*i));
    r.refs_end = out_.refs.size();
    out_.roads.push_back(std::move(r));
  }

  void relation(pbf_reader rel) {
    std::int64_t id = 0;
    protozero::iterator_range<pbf_reader::const_int32_iterator> roles, types;
    protozero::iterator_range<pbf_reader::const_sint64_iterator> memids;
    while (rel.next()) {
      switch (rel.tag_and_type()) {
        case protozero::tag_and_type(1, protozero::pbf_wire_type::varint): id = rel.get_int64(); break;
        case protozero::tag_and_type(8, protozero::pbf_wire_type::length_delimited):
          roles = rel.get_packed_int32();
          break;
        case protozero::tag_and_type(9, protozero::pbf_wire_type::length_delimited):
          memids = rel.get_packed_sint64();
          break;
        case protozero::tag_and_type(10, protozero::pbf_wire_type::length_delimited):
          types = rel.get_packed_enum();
          break;
        default: rel.skip();
      }
    }
    out_.relations.push_back(id);
    add_to_run(PbfBlock::Kind::kRelations, out_.relations.size() - 1, out_.relations.size());
    Delta ref;
    auto ro = roles.begin(), ty = types.begin();
    for (auto m = memids.begin(); m != memids.end() && ro != roles.end() && ty != types.end(); ++m, ++ro, ++ty) {
      c_.code(static_cast<std::uint32_t>(*ro));  // the role's string id, range-checked
      const int type = *ty;
      if (type < 0 || type > 2) throw osmium::pbf_error{"unknown relation member type"};
      out_.members.emplace_back(osmium::item_type(type + 1), ref.update(*m));
    }
    out_.members_end.push_back(out_.members.size());
  }
};

}  // namespace

void PbfBlock::clear() {
  runs.clear();
  nodes.clear();
  ways.clear();
  roads.clear();
  refs.clear();
  relations.clear();
  members_end.clear();
  members.clear();
}

void decode_block(std::string_view data, PbfBlock& out) {
  out.clear();
  try {
    const BlockContext c = read_context(data);
    Decoder d(c, out);
    pbf_reader block(data.data(), data.size());
    while (block.next(2, protozero::pbf_wire_type::length_delimited)) d.group(block.get_message());
  } catch (const protozero::exception& e) {
    throw osmium::pbf_error{std::string("PBF format error (") + e.what() + ")"};
  }
}

namespace {

RoadTags tags_of(const PbfBlock::Road& r) {
  const auto tag = [&r](std::size_t k) { return r.has[k] ? r.tags[k].c_str() : nullptr; };
  return {tag(0), tag(1), tag(2), tag(3), tag(4)};
}

}  // namespace

void replay(const PbfBlock& b, RoadHandler& h) {
  std::size_t road = 0;
  for (const PbfBlock::Run& run : b.runs) {
    if (run.kind == PbfBlock::Kind::kNodes) {
      h.nodes({b.nodes.data() + run.begin, run.end - run.begin});
      continue;
    }
    for (std::size_t i = run.begin; i < run.end; ++i) {
      switch (run.kind) {
        case PbfBlock::Kind::kNodes: break;  // above
        case PbfBlock::Kind::kWays:
          if (road < b.roads.size() && b.roads[road].way == i) {
            const PbfBlock::Road& r = b.roads[road++];
            h.highway_way(b.ways[i], tags_of(r), {b.refs.data() + r.refs_begin, r.refs_end - r.refs_begin});
          } else {
            h.other_way(b.ways[i]);
          }
          break;
        case PbfBlock::Kind::kRelations: {
          const std::size_t begin = i == 0 ? 0 : b.members_end[i - 1];
          h.relation(b.relations[i], {b.members.data() + begin, b.members_end[i] - begin});
          break;
        }
      }
    }
  }
}

}  // namespace dgkit::map::detail
