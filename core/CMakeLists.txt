# dgkit::core — the dataset format and what every layer shares. Light dependencies only
# (PROJ and pugixml stay private to src/georeference.cpp's OpenDRIVE <geoReference> reader).
add_library(dgkit_core
  src/camera.cpp
  src/checksum.cpp
  src/data_files.cpp
  src/dataset.cpp
  src/manifest_parse.cpp
  src/error.cpp
  src/fs.cpp
  src/future.cpp
  src/future_sampler.cpp
  src/future_regular.cpp
  src/geodesy.cpp
  src/pose_set.cpp
  src/pose_columns.cpp
  src/georeference.cpp
  src/pose.cpp
  src/progress.cpp
  src/runtime.cpp
  src/summary.cpp
  src/text.cpp)
add_library(dgkit::core ALIAS dgkit_core)
target_include_directories(dgkit_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(dgkit_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE GeographicLib::GeographicLib OpenSSL::Crypto PROJ::proj pugixml::pugixml $<BUILD_INTERFACE:dgkit_warnings>)
# Shipped data files (dgkit/core/data_files.hpp): share/dgkit relative to an installed tool's
# bin/, and the configured install folder (only this file sees the prefix).
file(RELATIVE_PATH _bin_to_data ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/dgkit)
set_source_files_properties(src/data_files.cpp PROPERTIES COMPILE_DEFINITIONS
  "DGKIT_BINDIR_TO_DATADIR=\"${_bin_to_data}\";DGKIT_INSTALL_DATADIR=\"${CMAKE_INSTALL_FULL_DATADIR}/dgkit\"")
dgkit_install_library(dgkit_core core)
install(FILES ${PROJECT_BINARY_DIR}/generated/dgkit/core/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dgkit/core
  COMPONENT dev)
