# dgkit::map — the road map: OpenStreetMap (libosmium) and OpenDRIVE (pugixml) readers into one
# RoadGraph, buildings and land use, routes over the graph, the map options and region, the
# warnings a cut extract deserves, and the parsed-graph cache. Below rasterize (the drawing),
# align_map (ICP onto the roads), sample and synth; it needs core and the two readers only, so
# `dgalign map` builds without CGAL and Embree. Each reader stays in its own translation units
# behind the headers: libosmium in src/osm*.cpp, pugixml in src/opendrive*.cpp.
add_library(dgkit_map
  src/cache.cpp
  src/graph.cpp
  src/opendrive.cpp
  src/opendrive_geometry.cpp
  src/opendrive_parse.cpp
  src/osm.cpp
  src/osm_areas.cpp
  src/osm_handler.cpp
  src/osm_pbf.cpp
  src/osm_pbf_block.cpp
  src/osm_project.cpp
  src/read_map.cpp
  src/route.cpp
  src/warnings.cpp)
add_library(dgkit::map ALIAS dgkit_map)
target_include_directories(dgkit_map PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_map
  PUBLIC dgkit::core nlohmann_json::nlohmann_json
  PRIVATE Osmium::Osmium pugixml::pugixml ZLIB::ZLIB PkgConfig::DEFLATE $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_map map)
set_source_files_properties(src/osm.cpp src/osm_handler.cpp src/osm_pbf.cpp src/osm_pbf_block.cpp
  PROPERTIES COMPILE_OPTIONS "-Wno-conversion;-Wno-shadow")
# libosmium's area builder trips a GCC 12 false positive (strlen of an empty user name).
set_source_files_properties(src/osm_areas.cpp PROPERTIES COMPILE_OPTIONS
  "-Wno-conversion;-Wno-shadow;-Wno-stringop-overread")
