// load_map and the warnings of a map read (load.hpp): one wording for every front end.
#include <string>

#include "dgkit/core/error.hpp"
#include "dgkit/map/load.hpp"

namespace dgkit::map {

namespace {

std::vector<std::string> opendrive_warnings(const MapStats& s) {
  std::vector<std::string> w;
  if (s.odr_contacts_missing > 0)
    w.push_back(std::to_string(s.odr_contacts_missing) +
                " road link(s) or junction connection(s) name a road that is not in the file; left unconnected");
  if (s.drivable_ways == 0)
    w.push_back("no road has a driving lane (" + std::to_string(s.odr_roads) +
                " roads in all): the road layer is empty");
  return w;
}

std::vector<std::string> osm_warnings(const MapStats& s) {
  std::vector<std::string> w;
  if (s.ways_with_missing_nodes > 0)
    w.push_back(std::to_string(s.ways_with_missing_nodes) + " drivable way(s) reference " +
                std::to_string(s.missing_node_refs) + " node(s) not in the file (first: way " +
                std::to_string(s.first_missing_way) + " -> node " + std::to_string(s.first_missing_node) +
                "); kept their known parts (" + std::to_string(s.ways_dropped) + " way(s) dropped)");
  if (s.drivable_ways == 0)
    w.push_back("no drivable highway ways (" + std::to_string(s.highway_ways) +
                " highway ways in all): the road layer is empty");
  return w;
}

}  // namespace

std::vector<std::string> warnings(const MapStats& s) {
  return s.odr_roads > 0 ? opendrive_warnings(s) : osm_warnings(s);
}

LoadedMap load_map(const MapLoad& how, const LocalFrame& frame) {
  LoadedMap out;
  if (how.cache == "none") {
    out.graph = read_map(how.map, frame, how.options);
  } else {
    if (how.cache.empty()) throw OptionError("map_cache", "''", "expected none, auto or a file name");
    const auto file = how.cache == "auto" ? default_map_cache(how.map) : std::filesystem::path(how.cache);
    MapCacheReport rep;
    out.graph = read_map_cached(how.map, frame, how.options, file, rep);
    out.cache_note = rep.note;
  }
  for (const std::string& w : warnings(out.graph.stats)) out.warnings.push_back("map '" + how.map.string() + "': " + w);
  return out;
}

}  // namespace dgkit::map
