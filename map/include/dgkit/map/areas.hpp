#pragma once
// Buildings and land use from OpenStreetMap, read with the same libosmium reader module as the
// road graph (src/osm_areas.cpp, beside src/osm.cpp): closed ways and multipolygon relations
// tagged building=*, landuse=*, leisure=*, natural=* (and a few others, see AreaKind),
// assembled into polygons with holes by libosmium's area assembler, projected into the frame.
// No libosmium types here.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dgkit/core/geodesy.hpp"
#include "dgkit/map/graph.hpp"

namespace dgkit::map {

enum class AreaKind : std::uint8_t {
  kBuilding,  // building=* (not "no")
  kGrass,     // landuse=grass|meadow|recreation_ground|village_green|cemetery|allotments|
              // farmland|orchard|greenfield, leisure=park|garden|pitch|common|golf_course|
              // playground, natural=grassland|scrub|heath
  kForest,    // landuse=forest, natural=wood
  kPaved,     // landuse=residential|commercial|retail|industrial|railway|construction|
              // education|garages|religious, amenity=parking|university|school|college
  kWater,     // natural=water, waterway=riverbank, landuse=reservoir|basin
};

struct Area {
  std::int64_t osm_id = 0;  // the way's id, or the relation's for multipolygons
  bool from_relation = false;
  AreaKind kind = AreaKind::kPaved;
  std::vector<Vec2> outer;               // counter-clockwise, not repeating the first point
  std::vector<std::vector<Vec2>> holes;  // clockwise
  // Buildings: height=* in metres (0 when absent or unparsable), building:levels=* (0 when
  // absent), min_height=* (m, 0 when absent).
  double height_m = 0.0, min_height_m = 0.0;
  double levels = 0.0;
};

struct AreaStats {
  std::int64_t buildings = 0, land = 0;   // polygons (one per outer ring)
  std::int64_t relations_incomplete = 0;  // multipolygons missing member ways (a cut extract)
  std::int64_t assembler_problems = 0;    // rings libosmium could not close or nest
};

struct Areas {
  std::vector<Area> buildings;  // AreaKind::kBuilding
  std::vector<Area> land;       // the other kinds
  AreaStats stats;
};

// Reads an OSM file (.osm, .osm.bz2, .osm.gz, .pbf; two passes: relations, then the rest).
// Throws DataError naming the file (and the line for XML syntax errors).
Areas read_osm_areas(const std::filesystem::path& file, const LocalFrame& frame);

// Parses a length tag ("12", "12.5 m", "12m"): metres, or 0 when absent, unparsable, another
// unit or not in (0, 1000).
double parse_length_m(const char* value);

}  // namespace dgkit::map
