#pragma once
// Road graph from OpenStreetMap (XML or PBF, read with libosmium) or OpenDRIVE (.xodr, read
// with pugixml: opendrive.hpp), projected into a local metric frame (core's LocalFrame: ENU of
// the dataset, or a frame given on the command line). No libosmium or pugixml types here: the
// readers live in src/osm.cpp and src/opendrive.cpp, behind this header; read_map picks one.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dgkit/core/geodesy.hpp"

namespace dgkit::map {

struct Vec2 {
  double x = 0.0;  // m, east (frame x)
  double y = 0.0;  // m, north (frame y)
};

struct Pose2 {
  double x = 0.0, y = 0.0;  // m, frame
  double yaw = 0.0;         // rad, ENU: 0 = east, counter-clockwise
};

// Drivable highway classes (highway=*). Everything else (footway, cycleway, path, steps,
// pedestrian, construction, ...) is counted and left out of the graph.
enum class RoadClass : std::uint8_t {
  kMotorway,
  kTrunk,
  kPrimary,
  kSecondary,
  kTertiary,
  kUnclassified,
  kResidential,
  kLivingStreet,
  kService,
  kTrack,
  kRoad,
};
std::string_view to_string(RoadClass c);
// Maps an OSM highway value ("primary", "primary_link", ...) to a class; false if not drivable.
bool parse_road_class(std::string_view highway, RoadClass& out);
// Carriageway width used when the way has neither width=* nor lanes=* (m).
double default_width(RoadClass c);
// Lane width used with lanes=* (m).
inline constexpr double kLaneWidth = 3.25;

// Direction of travel allowed on a way: oneway=yes|true|1 and junction=roundabout|circular
// (and highway=motorway, where OSM implies it) give kForward, oneway=-1|reverse gives
// kBackward, oneway=no|false|0 or no tag gives kBoth.
enum class Direction : std::int8_t { kBackward = -1, kBoth = 0, kForward = 1 };
// The direction of a way from its tags (nullptr = tag absent).
Direction parse_direction(const char* oneway, const char* junction, RoadClass c);

struct Way {
  std::int64_t osm_id = 0;
  RoadClass cls = RoadClass::kRoad;
  double width_m = 0.0;
  int lanes = 0;  // 0 when not tagged
  Direction direction = Direction::kBoth;
  std::vector<std::uint32_t> nodes;  // graph node indices, in way order
};

// A directed edge between consecutive nodes of a way (two per segment on two-way roads).
struct Edge {
  std::uint32_t from = 0, to = 0;
  std::uint32_t way = 0;  // index into RoadGraph::ways
  double length = 0.0;    // m
};

// What reading a real, cut extract found. Nothing here is an error unless MapOptions::strict.
struct MapStats {
  std::int64_t nodes = 0, ways = 0, relations = 0;
  std::int64_t highway_ways = 0;          // ways with any highway=* tag
  std::int64_t drivable_ways = 0;         // of those, in a drivable class
  std::int64_t nodes_outside_bounds = 0;  // nodes outside the file's <bounds> (0 without bounds)
  bool has_bounds = false;
  std::int64_t missing_node_refs = 0;  // node references of drivable ways not in the file
  std::int64_t ways_with_missing_nodes = 0;
  std::int64_t ways_dropped = 0;  // fewer than 2 known nodes left
  std::int64_t ways_split = 0;    // extra pieces from splitting at missing nodes
  std::int64_t relation_members = 0;
  std::int64_t relation_members_missing = 0;
  std::int64_t first_missing_way = 0, first_missing_node = 0;  // for the warning
  // OpenDRIVE only (read_opendrive; ways/drivable_ways then count roads and roads with a
  // driving lane): junctions, the road-to-road contacts found through <link> and <junction>
  // (and those naming a road or junction that is not in the file), and the frame.
  std::int64_t odr_roads = 0, odr_junctions = 0, odr_contacts = 0, odr_contacts_missing = 0;
  // True when the graph is in the file's own inertial frame (x east, y north, m) rather than
  // the requested LocalFrame: an OpenDRIVE file without <geoReference>, or MapOptions::file_frame.
  bool file_frame = false;
  bool operator==(const MapStats&) const = default;  // field by field (not the padding bytes)
};

// An axis-aligned box of the frame (m).
struct MapRegion {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};

struct MapOptions {
  // Turn a drivable way that references a node not in the file into a DataError (OSM).
  bool strict = false;
  // OpenDRIVE: keep the file's inertial x/y (m) even when it has a <geoReference>; the
  // LocalFrame argument is then unused (crops at --x/--y in the file's own coordinates).
  bool file_frame = false;
  // OpenDRIVE: step between samples of poly3/paramPoly3 reference lines and of roads whose
  // lane widths or offset vary (m); lines with constant lanes are sampled at their ends, arcs
  // and spirals for a chord error of 2 cm (steps from this to 5 m). Every geometry and
  // lane-section boundary is a sample too.
  double opendrive_step_m = 0.5;
  // OSM: keep only the drivable ways with a segment whose bounding box meets this box of the
  // frame (m), each way whole, and the nodes they use, so that the graph (and its memory and
  // projection time) grows with the region and not with the map. MapStats still count the
  // whole file; a cached map is cached whole. Unset: every way.
  std::optional<MapRegion> region;
};

struct Match {
  std::uint32_t edge = 0;
  double t = 0.0;         // position along the edge, 0 at from, 1 at to
  Vec2 point;             // the projection of the query onto the edge
  double distance = 0.0;  // m
};

class RoadGraph {
 public:
  std::vector<Vec2> nodes;             // frame coordinates
  std::vector<std::int64_t> node_ids;  // OSM ids (0 for built nodes)
  std::vector<Way> ways;
  std::vector<Edge> edges;
  std::vector<std::vector<std::uint32_t>> out_edges;  // per node, edge indices
  std::vector<std::vector<std::uint32_t>> in_edges;
  MapStats stats;

  // Adds a way through the given nodes (created when node_ids match 0 / are new).
  std::uint32_t add_node(Vec2 p, std::int64_t osm_id = 0);
  void add_way(Way way);  // creates its edges
  // Builds the adjacency lists and the matching grid; call after the last add_way.
  void finalize(double cell_m = 50.0);

  Vec2 point_on(const Match& m) const;
  // Nearest edge to p within max_dist whose direction is within max_angle (rad) of yaw;
  // yaw < -10 means "any direction". The cost is distance + heading_weight * |angle|.
  std::optional<Match> match(Vec2 p, double yaw, double max_dist, double max_angle = 1.2,
                             double heading_weight = 5.0) const;

 private:
  double cell_ = 50.0;
  double min_x_ = 0, min_y_ = 0;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<std::uint32_t>> grid_;  // cell -> edges whose box touches it
};

// Reads an OSM file (.osm, .osm.bz2, .osm.gz, .pbf) and builds the graph of its drivable ways
// in frame. Throws DataError naming the file (and line for XML syntax errors).
RoadGraph read_osm(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts = {});

// The map reader for a file name: OpenDRIVE for .xodr (any case), OpenStreetMap otherwise.
RoadGraph read_map(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts = {});
// True when read_map reads file as OpenDRIVE.
bool is_opendrive_file(const std::filesystem::path& file);

// Human-readable one-paragraph summary of stats (counts of what was cut or missing).
std::string describe(const MapStats& s);

}  // namespace dgkit::map
