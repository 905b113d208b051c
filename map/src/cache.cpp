// The road graph cache file (map_cache.hpp). Layout, native byte order (a cache of this
// machine, not an exchange format):
//   "dgkit-graph\n" u32 version, u32 number of MapStats fields, 64 hex chars of the map's SHA-256,
//   u32 options (bit 0: strict), u64 nodes, u64 ways, lat[nodes] lon[nodes] f64, ids[nodes]
//   i64, per way: i64 osm id, u8 class, i8 direction, i32 lanes, f64 width, u32 n, u32[n]
//   nodes; MapStats field by field (i64, bools as u8; no padding bytes, so the same map gives
//   the same file); then 64 hex chars, the SHA-256 of everything before.
#include "dgkit/map/cache.hpp"

#include <cstring>
#include <span>
#include <type_traits>

#include "dgkit/core/checksum.hpp"
#include "dgkit/core/fs.hpp"
#include "osm_roads.hpp"

namespace dgkit::map {

namespace {

constexpr char kMagic[] = "dgkit-graph\n";
constexpr std::uint32_t kVersion = 2;  // 1 wrote MapStats as its raw bytes, padding included

// Every field of MapStats, in file order (a field added to MapStats must be added here).
template <class S, class F>
void for_each_stat(S& s, F&& f) {
  for (auto* v : {&s.nodes, &s.ways, &s.relations, &s.highway_ways, &s.drivable_ways, &s.nodes_outside_bounds,
                  &s.missing_node_refs, &s.ways_with_missing_nodes, &s.ways_dropped, &s.ways_split, &s.relation_members,
                  &s.relation_members_missing, &s.first_missing_way, &s.first_missing_node, &s.odr_roads,
                  &s.odr_junctions, &s.odr_contacts, &s.odr_contacts_missing})
    f(*v);
  for (auto* b : {&s.has_bounds, &s.file_frame}) f(*b);
}
constexpr std::uint32_t kStatFields = 20;
// 18 int64 and 2 bools with their padding: a new field changes the size, and must be listed above.
static_assert(sizeof(MapStats) == 160, "MapStats changed: add the new field to for_each_stat and kStatFields");

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    out.append(p, sizeof(T));
  }
  template <class T>
  void put_all(const std::vector<T>& v) {
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string out;
};

// Reads from a buffer; every read past its end sets bad (never throws, never reads outside).
class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <class T>
  T get() {
    T v{};
    if (in_.size() - pos_ < sizeof(T))
      bad = true;
    else
      std::memcpy(&v, in_.data() + pos_, sizeof(T)), pos_ += sizeof(T);
    return v;
  }
  template <class T>
  bool get_all(std::vector<T>& v, std::uint64_t n) {
    if (n > (in_.size() - pos_) / sizeof(T)) return !(bad = true);
    v.resize(n);
    std::memcpy(v.data(), in_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  std::string_view take(std::size_t n) {
    if (in_.size() - pos_ < n) return bad = true, std::string_view{};
    const auto s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t pos() const { return pos_; }
  bool bad = false;

 private:
  std::string_view in_;
  std::size_t pos_ = 0;
};

std::uint32_t option_bits(const MapOptions& o) { return o.strict ? 1u : 0u; }

std::string serialize(const OsmRoads& r, const std::string& sha, std::uint32_t options) {
  Writer w;
  w.out.append(kMagic);
  w.put(kVersion);
  w.put(kStatFields);
  w.out.append(sha);
  w.put(options);
  w.put(static_cast<std::uint64_t>(r.node_ids.size()));
  w.put(static_cast<std::uint64_t>(r.ways.size()));
  w.put_all(r.lat);
  w.put_all(r.lon);
  w.put_all(r.node_ids);
  for (const Way& way : r.ways) {
    w.put(way.osm_id);
    w.put(static_cast<std::uint8_t>(way.cls));
    w.put(static_cast<std::int8_t>(way.direction));
    w.put(static_cast<std::int32_t>(way.lanes));
    w.put(way.width_m);
    w.put(static_cast<std::uint32_t>(way.nodes.size()));
    w.put_all(way.nodes);
  }
  for_each_stat(r.stats, [&w](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, bool>)
      w.put(static_cast<std::uint8_t>(v ? 1 : 0));
    else
      w.put(v);
  });
  const auto* p = reinterpret_cast<const std::uint8_t*>(w.out.data());
  w.out += sha256_hex(std::span(p, w.out.size()));
  return std::move(w.out);
}

// The roads of a cache file, or a note saying why it does not serve.
bool deserialize(std::string_view in, const std::string& sha, std::uint32_t options, OsmRoads& r, std::string& note) {
  if (in.size() < 64 || in.substr(0, std::strlen(kMagic)) != kMagic) return note = "not a dgkit graph cache", false;
  const auto body = in.substr(0, in.size() - 64);
  const auto* p = reinterpret_cast<const std::uint8_t*>(body.data());
  if (sha256_hex(std::span(p, body.size())) != in.substr(in.size() - 64)) return note = "corrupt (checksum)", false;
  Reader rd(body);
  (void)rd.take(std::strlen(kMagic));
  if (rd.get<std::uint32_t>() != kVersion || rd.get<std::uint32_t>() != kStatFields)
    return note = "written by another dgkit version", false;
  if (rd.take(64) != sha) return note = "made from another version of the map", false;
  if (rd.get<std::uint32_t>() != options) return note = "made with other map options", false;
  const auto nodes = rd.get<std::uint64_t>(), ways = rd.get<std::uint64_t>();
  if (!rd.get_all(r.lat, nodes) || !rd.get_all(r.lon, nodes) || !rd.get_all(r.node_ids, nodes))
    return note = "truncated", false;
  for (std::uint64_t i = 0; i < ways && !rd.bad; ++i) {
    Way w;
    w.osm_id = rd.get<std::int64_t>();
    w.cls = static_cast<RoadClass>(rd.get<std::uint8_t>());
    w.direction = static_cast<Direction>(rd.get<std::int8_t>());
    w.lanes = rd.get<std::int32_t>();
    w.width_m = rd.get<double>();
    rd.get_all(w.nodes, rd.get<std::uint32_t>());
    for (const auto n : w.nodes)
      if (n >= nodes) return note = "corrupt (node index)", false;
    r.ways.push_back(std::move(w));
  }
  for_each_stat(r.stats, [&rd](auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, bool>)
      v = rd.get<std::uint8_t>() != 0;
    else
      v = rd.get<std::decay_t<decltype(v)>>();
  });
  if (rd.bad || rd.pos() != body.size()) return note = "truncated", false;
  return true;
}

}  // namespace

std::filesystem::path default_map_cache(const std::filesystem::path& map) {
  return map.parent_path() / (map.filename().string() + ".dgkit-graph");
}

namespace {

RoadGraph read_osm_cached(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts,
                          const std::filesystem::path& cache_file, MapCacheReport& report) {
  const std::string sha = sha256_file(file);
  const std::uint32_t options = option_bits(opts);
  if (std::error_code ec; std::filesystem::is_regular_file(cache_file, ec)) {
    OsmRoads roads;
    std::string why;
    try {
      if (deserialize(read_file(cache_file), sha, options, roads, why)) {
        report.hit = true;
        return project(roads, frame, opts.region);
      }
    } catch (const std::exception& e) {
      why = e.what();
    }
    report.note = "cache file '" + cache_file.string() + "' ignored: " + why;
  }
  const OsmRoads roads = read_osm_roads(file, opts);
  try {
    write_file_atomic(cache_file, serialize(roads, sha, options));
    report.written = true;
  } catch (const std::exception& e) {
    report.note += (report.note.empty() ? "" : "; ") + std::string("cache file not written: ") + e.what();
  }
  return project(roads, frame, opts.region);
}

}  // namespace

RoadGraph read_map_cached(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts,
                          const std::filesystem::path& cache_file, MapCacheReport& report) {
  report = {};
  if (is_opendrive_file(file)) return read_map(file, frame, opts);  // a town: not cached, nothing to say
  if (!std::filesystem::is_regular_file(file)) return read_map(file, frame, opts);  // its error
  RoadGraph g = read_osm_cached(file, frame, opts, cache_file, report);
  release_freed_memory();  // the whole file's roads, read or loaded, are gone
  return g;
}

}  // namespace dgkit::map
