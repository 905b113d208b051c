# dgkit::synth — the synthetic world of dgsynth: a renderer (World from OSM, domain styles, an
# Embree ray-cast front camera; src/world*.cpp, src/render*.cpp, src/style*.cpp) and the
# vehicle simulation and raw-format writers (src/drive*.cpp, src/writers*.cpp). Every source
# file of src/ is part of the library (globbed, so a new file needs no edit here). Embree
# stays behind the public header: only src/ includes it.
file(GLOB DGKIT_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dgkit_synth ${DGKIT_SYNTH_SOURCES})
add_library(dgkit::synth ALIAS dgkit_synth)
target_include_directories(dgkit_synth PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dgkit_synth
  PUBLIC dgkit::core dgkit::rasterize Eigen3::Eigen opencv_core
  PRIVATE dgkit::convert embree TBB::tbb CGAL::CGAL GeographicLib::GeographicLib opencv_imgproc opencv_imgcodecs $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_synth synth)
# CGAL (roof and land use triangulation) only in world_triangulate.cpp, with its warnings off.
set_source_files_properties(src/world_triangulate.cpp PROPERTIES
  COMPILE_OPTIONS "-Wno-conversion;-Wno-shadow;-fno-sanitize=vptr")  # see rasterize/CMakeLists.txt
