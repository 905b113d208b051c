#pragma once
// OpenDRIVE <geoReference>: the PROJ string (PROJ.4 style) that places a file's inertial frame
// (x east, y north, metres) on the globe. Read with pugixml and transformed with PROJ, both
// private to src/georeference.cpp, so the OpenDRIVE road reader (rasterize) and the CARLA
// source reader (convert) give the same latitude/longitude.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "dgkit/core/geodesy.hpp"

namespace dgkit {

class GeoReference {
 public:
  // definition: the text of <geoReference> (CDATA or not). A string without +proj= is taken
  // as +proj=tmerc (CARLA's default, e.g. Town01's "+lat_0=49 +lon_0=8"), and one without
  // +ellps/+datum/+a/+R as +ellps=WGS84. Throws DataError(file, 0, "<geoReference>: ...")
  // when PROJ cannot build a transformation to WGS84 (EPSG:4326).
  GeoReference(const std::string& definition, const std::string& file = {});
  ~GeoReference();
  GeoReference(GeoReference&&) noexcept;
  GeoReference& operator=(GeoReference&&) noexcept;

  // The file's inertial x/y (m) to latitude/longitude (deg, WGS84); alt 0. Not thread-safe
  // (one PROJ context per object).
  GeoPoint to_wgs84(double x, double y) const;
  // The PROJ string as given to PROJ (after the defaults above).
  const std::string& definition() const { return definition_; }

 private:
  struct Impl;
  std::string definition_;
  std::unique_ptr<Impl> impl_;
};

// The text of <OpenDRIVE><header><geoReference> of an OpenDRIVE file, trimmed; nullopt when
// the header has none (or it is empty). Throws DataError for a missing or malformed file
// (with the line of an XML error).
std::optional<std::string> read_opendrive_georeference(const std::filesystem::path& xodr);

// 1-based line of a byte offset into text (pugixml reports offsets).
std::int64_t line_of_offset(const std::string& text, std::ptrdiff_t offset);

}  // namespace dgkit
