#pragma once
// The parsed OpenDRIVE model (internal to rasterize/src): what opendrive_parse.cpp reads with
// pugixml and opendrive.cpp turns into RoadGraph ways. No pugixml types here.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/map/graph.hpp"
#include "dgkit/map/opendrive.hpp"

namespace dgkit::map::opendrive {

struct Lane {
  int id = 0;
  bool drive = false, bidirectional = false;
  std::vector<Cubic> widths, borders;  // s0 = sOffset, relative to the section start
};
struct Section {
  double s = 0.0;
  std::vector<Lane> left, right;  // by |id| ascending (from the centre lane outwards)
};
struct Link {
  bool junction = false;
  std::string id;
  int contact = -1;  // 0 start, 1 end, -1 not given
};
struct Road {
  std::string id;
  std::int64_t num_id = 0;
  bool lht = false;
  RoadClass cls = RoadClass::kRoad;
  std::vector<PlanGeometry> geoms;
  std::vector<Cubic> offsets;
  std::vector<Section> sections;
  std::optional<Link> link[2];  // predecessor (at start), successor (at end)
  double end_s = 0.0;
};
struct Connection {
  std::string incoming, connecting;
  int contact = 0;
};
struct Junction {
  std::string id;
  std::vector<Connection> connections;
};

struct Document {
  std::vector<Road> roads;
  std::vector<Junction> junctions;
  std::string georeference;  // <header><geoReference>, trimmed; "" when none
};

// Reads and checks an OpenDRIVE file: DataError naming the file, the line and the element.
Document parse(const std::filesystem::path& path);

}  // namespace dgkit::map::opendrive
