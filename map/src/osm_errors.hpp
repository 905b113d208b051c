#pragma once
// libosmium's exceptions as DataErrors naming the map file (and the line and column of an XML
// error). Shared by the two readers of the one OSM reader module: osm.cpp (roads) and
// osm_areas.cpp (buildings and land use).
#include <osmium/io/any_input.hpp>
#include <protozero/exception.hpp>

#include <stdexcept>
#include <string>
#include <utility>

#include "dgkit/core/error.hpp"

namespace dgkit::map::detail {

// Runs read(); a libosmium error it throws becomes a DataError for file.
template <class Read>
void with_osm_errors(const std::string& file, Read&& read) {
  try {
    std::forward<Read>(read)();
  } catch (const osmium::xml_error& e) {
    throw DataError(file, static_cast<std::int64_t>(e.line),
                    "OSM XML: " + e.error_string + " (column " + std::to_string(e.column) + ")");
  } catch (const osmium::format_version_error& e) {
    throw DataError(file, 0, std::string("OSM XML: ") + e.what());
  } catch (const osmium::pbf_error& e) {
    throw DataError(file, 0, std::string("OSM PBF: ") + e.what());
  } catch (const protozero::exception& e) {  // libosmium's PBF reader lets protozero's errors through
    throw DataError(file, 0, std::string("OSM PBF: malformed protobuf (") + e.what() + ")");
  } catch (const osmium::io_error& e) {
    throw DataError(file, 0, std::string("OSM: ") + e.what());
  } catch (const std::range_error& e) {  // libosmium: invalid ids / coordinates
    throw DataError(file, 0, std::string("OSM: ") + e.what());
  }
}

}  // namespace dgkit::map::detail
