# libFuzzer targets, one per parser (built only with -DDGKIT_FUZZ=ON and clang; the top-level
# CMakeLists.txt then instruments every target with ASan+UBSan and fuzzer coverage).
# Run them with scripts/fuzz.sh; seed corpora are in fuzz/corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DGKIT_FUZZ needs clang (CC=clang-14 CXX=clang++-14)")
endif()

# The parser of train's config files without the rest of its library: LibTorch need not be built
# with the sanitizers for the fuzzers. The OSM reader is dgkit::map's own, built in every build.
add_library(dgkit_fuzz_parsers STATIC
  ${PROJECT_SOURCE_DIR}/train/src/options.cpp
  ${PROJECT_SOURCE_DIR}/train/src/options_check.cpp)
target_include_directories(dgkit_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/train/include)
target_link_libraries(dgkit_fuzz_parsers PUBLIC dgkit::core dgkit::map nlohmann_json::nlohmann_json)

set(DGKIT_FUZZ_TARGETS oxts_line kitti_timestamps kitti_calib robotcar carla_json carla_recorder
  manifest dataset predictions osm osm_pbf traj_tum traj_kitti frame_tags train_config)
add_custom_target(dgkit_fuzz)
foreach(t IN LISTS DGKIT_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_target.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE DGKIT_FUZZ_ENTRY=${t})
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE dgkit::core dgkit::convert dgkit::metrics dgkit::align
    dgkit_fuzz_parsers)
  add_dependencies(dgkit_fuzz fuzz_${t})
endforeach()
