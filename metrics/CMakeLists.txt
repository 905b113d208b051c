# dgkit::metrics — predictions files, the metrics researchers report, their figures (cairo),
# the HTML report and the domain-shift diagnostics (OpenCV for images).
add_library(dgkit_metrics
  src/ade.cpp
  src/ade_json.cpp
  src/ade_report.cpp
  src/ade_frame.cpp
  src/ade_score.cpp
  src/baselines.cpp
  src/bootstrap.cpp
  src/compare.cpp
  src/compare_render.cpp
  src/compare_stats.cpp
  src/diagnose.cpp
  src/diagnose_render.cpp
  src/figures.cpp
  src/figures_overlay.cpp
  src/gap.cpp
  src/gap_render.cpp
  src/plot.cpp
  src/plot_chart.cpp
  src/plot_overlay.cpp
  src/predictions.cpp
  src/report.cpp
  src/routemaps.cpp
  src/tags.cpp)
add_library(dgkit::metrics ALIAS dgkit_metrics)
target_include_directories(dgkit_metrics PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_metrics PUBLIC dgkit::core nlohmann_json::nlohmann_json PRIVATE TBB::tbb Cairo::Cairo OpenSSL::Crypto
  opencv_core opencv_imgproc opencv_imgcodecs $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_metrics metrics)
