// The map reader for a file name, so every tool accepts OpenStreetMap and OpenDRIVE alike.
#include <algorithm>
#include <cctype>

#include "dgkit/map/graph.hpp"
#include "dgkit/map/opendrive.hpp"

namespace dgkit::map {

bool is_opendrive_file(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".xodr";
}

RoadGraph read_map(const std::filesystem::path& file, const LocalFrame& frame, const MapOptions& opts) {
  return is_opendrive_file(file) ? read_opendrive(file, frame, opts) : read_osm(file, frame, opts);
}

}  // namespace dgkit::map
