# dgkit::align — trajectory association, alignment (Umeyama via Eigen) and APE/RPE.
# Depends on dgkit::core and Eigen only.
add_library(dgkit_align
  src/traj.cpp
  src/traj_io.cpp)
add_library(dgkit::align ALIAS dgkit_align)
target_include_directories(dgkit_align PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_align
  PUBLIC dgkit::core Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_align align HEADERS dgkit/align/traj.hpp)

if(NOT DGKIT_BUILD_ALIGN_MAP)  # PCL: see the top-level CMakeLists.txt
  return()
endif()
# dgkit::align_map — ICP of dataset trajectories onto OSM or OpenDRIVE roads (`dgalign map`), pose
# sets. It sits above dgkit::align and dgkit::map (the one reader of road maps), not in either:
# dgkit::align would otherwise give `dgalign traj` libosmium, and dgkit::map would give every
# crop user PCL. PCL is private to the library (src/map_target.cpp, src/map_icp.cpp, through
# src/map_pcl.hpp): the header (dgkit/align/map.hpp) has no PCL type.
add_library(dgkit_align_map
  src/map.cpp
  src/map_icp.cpp
  src/map_target.cpp)
add_library(dgkit::align_map ALIAS dgkit_align_map)
target_link_libraries(dgkit_align_map
  PUBLIC dgkit::align dgkit::map nlohmann_json::nlohmann_json
  PRIVATE PCL::PCL $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_align_map align_map HEADERS dgkit/align/map.hpp)
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as inlined from PCL's ICP.
set_source_files_properties(src/map_icp.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
