# dgkit::core — the dataset format and what every layer shares. Light dependencies only
# (PROJ and pugixml stay private to src/georeference.cpp's OpenDRIVE <geoReference> reader).
add_library(dgkit_core
  src/checksum.cpp
  src/dataset.cpp
  src/error.cpp
  src/fs.cpp
  src/future.cpp
  src/geodesy.cpp
  src/pose_set.cpp
  src/georeference.cpp
  src/pose.cpp
  src/progress.cpp
  src/runtime.cpp
  src/summary.cpp
  src/text.cpp)
add_library(dgkit::core ALIAS dgkit_core)
target_include_directories(dgkit_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(dgkit_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE GeographicLib::GeographicLib OpenSSL::Crypto PROJ::proj pugixml::pugixml dgkit_warnings)
