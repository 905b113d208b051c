# dgkit::metrics — predictions files and the metrics researchers report.
add_library(dgkit_metrics
  src/ade.cpp
  src/compare.cpp
  src/predictions.cpp)
add_library(dgkit::metrics ALIAS dgkit_metrics)
target_include_directories(dgkit_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dgkit_metrics PUBLIC dgkit::core PRIVATE nlohmann_json::nlohmann_json TBB::tbb dgkit_warnings)
