# Benchmarks: each prints its speed as a ratio against a baseline measured in the same run.
find_package(benchmark REQUIRED)
add_executable(bench_convert bench_convert.cpp bench_convert_sources.cpp)
target_link_libraries(bench_convert PRIVATE dgkit::convert benchmark::benchmark
  opencv_core opencv_imgproc opencv_imgcodecs dgkit_warnings
  opencv_videoio)  # the comma2k19 case: its HEVC video, and the bare decode loop
target_compile_definitions(bench_convert PRIVATE DGKIT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")

add_executable(bench_eval bench_eval.cpp)
target_link_libraries(bench_eval PRIVATE dgkit::metrics nlohmann_json::nlohmann_json TBB::tbb dgkit_warnings)
target_compile_definitions(bench_eval PRIVATE DGKIT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(DGKIT_BUILD_TRAIN)
  add_executable(bench_train bench_train.cpp)
  target_link_libraries(bench_train PRIVATE dgkit::train nlohmann_json::nlohmann_json dgkit_warnings)
  target_compile_definitions(bench_train PRIVATE DGKIT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(bench_train PRIVATE ${PROJECT_SOURCE_DIR}/train/src)  # detail::to_tensors
endif()

if(DGKIT_BUILD_RASTERIZE)
  add_executable(bench_raster bench_raster.cpp bench_raster_mapsize.cpp)
  target_link_libraries(bench_raster PRIVATE dgkit::rasterize opencv_core opencv_imgproc nlohmann_json::nlohmann_json TBB::tbb
    Osmium::Osmium dgkit_warnings)
  # libosmium's headers (the map generator of figure 5) trip -Wconversion and -Wshadow.
  set_source_files_properties(bench_raster_mapsize.cpp PROPERTIES COMPILE_OPTIONS "-Wno-conversion;-Wno-shadow")
  target_compile_definitions(bench_raster PRIVATE DGKIT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
    DGKIT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

  add_executable(bench_synth bench_synth.cpp)
  target_link_libraries(bench_synth PRIVATE dgkit::synth TBB::tbb dgkit_warnings)
  target_compile_definitions(bench_synth PRIVATE DGKIT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
endif()

if(DGKIT_BUILD_ALIGN_MAP)
  add_executable(bench_align bench_align.cpp)
  target_link_libraries(bench_align PRIVATE dgkit::align_map dgkit::rasterize nlohmann_json::nlohmann_json dgkit_warnings)
  target_compile_definitions(bench_align PRIVATE DGKIT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    DGKIT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
endif()
