// OSM road reading: PBF files through the PBF decoder of osm_pbf.cpp, everything else (XML,
// .bz2, .gz) through libosmium's reader, both
// into one handler (osm_handler.hpp) that turns drivable highway ways into graph ways and counts
// what a cut extract lacks. With osm_areas.cpp, the translation units that include libosmium.
#include <osmium/handler.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/thread/pool.hpp>
#include <osmium/visitor.hpp>

#if defined(__GLIBC__)
#include <malloc.h>  // malloc_trim
#endif

#include "dgkit/core/error.hpp"
#include "dgkit/map/graph.hpp"
#include "osm_errors.hpp"
#include "osm_handler.hpp"
#include "osm_pbf.hpp"
#include "osm_roads.hpp"

namespace dgkit::map {

namespace {

// libosmium's objects to the handler's plain values.
class OsmiumRoads : public osmium::handler::Handler {
 public:
  explicit OsmiumRoads(detail::RoadHandler& h) : h_(h) {}
  void node(const osmium::Node& n) { h_.node(n.id(), n.location()); }
  void way(const osmium::Way& w) {
    const osmium::TagList& t = w.tags();
    const detail::RoadTags tags{t["highway"], t["lanes"], t["width"], t["oneway"], t["junction"]};
    if (tags.highway == nullptr) return h_.other_way(w.id());
    refs_.clear();
    for (const auto& nr : w.nodes()) refs_.push_back(nr.ref());
    h_.highway_way(w.id(), tags, refs_);
  }
  void relation(const osmium::Relation& r) {
    members_.clear();
    for (const auto& m : r.members()) members_.emplace_back(m.type(), m.ref());
    h_.relation(r.id(), members_);
  }

 private:
  detail::RoadHandler& h_;
  std::vector<std::int64_t> refs_;
  std::vector<detail::Member> members_;
};

}  // namespace

std::uint32_t OsmRoads::add_node(double node_lat, double node_lon, std::int64_t id) {
  lat.push_back(node_lat);
  lon.push_back(node_lon);
  node_ids.push_back(id);
  return static_cast<std::uint32_t>(node_ids.size() - 1);
}

OsmRoads read_osm_roads_with_libosmium(const std::filesystem::path& path, const MapOptions& opts) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) throw DataError(file, 0, "no such map file");
  OsmRoads g;
  detail::with_osm_errors(file, [&] {
    // PBF blocks are inflated and decoded on this pool while the handler runs here. libosmium's
    // default pool is the cores less two (one thread on two cores); no metadata (versions,
    // timestamps, users) is decoded: nothing here reads it.
    osmium::thread::Pool pool{detail::decode_threads()};
    osmium::io::Reader reader{osmium::io::File{file}, pool, osmium::io::read_meta::no};
    detail::RoadHandler roads{file, opts, g};
    roads.set_bounds(reader.header().box());
    OsmiumRoads adapter{roads};
    osmium::apply(reader, adapter);
    reader.close();
    roads.finish();
  });
  return g;
}

OsmRoads read_osm_roads(const std::filesystem::path& path, const MapOptions& opts) {
  const std::string file = path.string();
  if (!std::filesystem::is_regular_file(path)) throw DataError(file, 0, "no such map file");
  if (osmium::io::File{file}.format() == osmium::io::file_format::pbf) {
    OsmRoads g;
    bool read = false;
    detail::with_osm_errors(file, [&] {
      detail::RoadHandler roads{file, opts, g};
      read = detail::read_pbf_roads(file, roads);
      if (read) roads.finish();
    });
    if (read) return g;
  }
  return read_osm_roads_with_libosmium(path, opts);
}

void release_freed_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

RoadGraph read_osm(const std::filesystem::path& path, const LocalFrame& frame, const MapOptions& opts) {
  RoadGraph g = project(read_osm_roads(path, opts), frame, opts.region);
  release_freed_memory();
  return g;
}

}  // namespace dgkit::map
