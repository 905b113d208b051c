# Three tiers: unit tests of each layer (one GTest binary), golden command-line tests that run
# the real tools on fixtures (tests/cli/*.cmake), and broken fixtures with expected messages.
find_package(GTest REQUIRED)
include(GoogleTest)

# One binary; the parts of it whose library a DGKIT_WITH_* option left out are not compiled.
add_executable(dgkit_tests
  unit/test_main.cpp
  unit/test_text.cpp
  unit/test_camera.cpp
  unit/test_geodesy.cpp
  unit/test_pose.cpp
  unit/test_dataset.cpp
  unit/test_future.cpp
  unit/test_kitti.cpp
  unit/test_pipeline.cpp
  unit/test_convert_stages.cpp
  unit/test_metrics.cpp
  unit/test_metrics_stages.cpp
  unit/test_metrics_render.cpp
  unit/test_bootstrap.cpp
  unit/test_metrics_intervals.cpp
  unit/test_metrics_gap.cpp
  unit/test_metrics_tags.cpp
  unit/test_metrics_reference.cpp
  unit/test_figures_stages.cpp
  unit/test_report.cpp
  unit/test_robotcar.cpp
  unit/test_carla.cpp
  unit/test_comma2k19.cpp
  unit/test_bench2drive.cpp
  unit/test_nuscenes.cpp
  unit/test_align.cpp
  unit/test_view.cpp
  unit/test_mcap.cpp
  unit/test_map.cpp
  unit/test_map_pbf.cpp
  unit/test_map_pbf_decoder.cpp
  unit/test_map_cache.cpp
  unit/test_opendrive.cpp)
target_link_libraries(dgkit_tests PRIVATE dgkit::core dgkit::convert dgkit::metrics dgkit::align dgkit::view
  dgkit::map Osmium::Osmium GTest::gtest opencv_core opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json dgkit_warnings
  opencv_videoio)  # test_comma2k19 writes HEVC through OpenCV's FFmpeg
if(DGKIT_BUILD_RASTERIZE)
  target_sources(dgkit_tests PRIVATE
    unit/test_raster_coverage.cpp
    unit/test_raster_crop.cpp
    unit/test_raster_packed.cpp
    unit/test_png_decode.cpp
    unit/test_raster_tiles.cpp
    unit/test_raster_region.cpp
    unit/test_fuzz_regressions.cpp  # the OSM parser's entry point is in it
    unit/test_synth_drive.cpp
    unit/test_synth_recipe.cpp
    unit/test_synth_render.cpp
    unit/test_synth_traffic.cpp
    unit/test_train_option_rules.cpp  # dgkit::train_options, torch-free
    unit/test_train_sample_options.cpp)
  target_link_libraries(dgkit_tests PRIVATE dgkit::rasterize dgkit::synth dgkit::sample dgkit::train_options
    Osmium::Osmium)
endif()
if(DGKIT_BUILD_ALIGN_MAP)
  target_sources(dgkit_tests PRIVATE unit/test_align_map.cpp)
  target_link_libraries(dgkit_tests PRIVATE dgkit::align_map)
endif()
# The metrics' stage headers (metrics/src/*_stages.hpp), tested on their own.
target_include_directories(dgkit_tests PRIVATE ${PROJECT_SOURCE_DIR}/metrics/src)
# The road reader's two OSM decoders are internal to map/src (test_map_pbf_decoder.cpp).
target_include_directories(dgkit_tests PRIVATE ${PROJECT_SOURCE_DIR}/map/src)
# The stages of convert() are internal to convert/src (test_convert_stages.cpp).
target_include_directories(dgkit_tests PRIVATE ${PROJECT_SOURCE_DIR}/convert/src)
target_compile_definitions(dgkit_tests PRIVATE
  DGKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DGKIT_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples")
gtest_discover_tests(dgkit_tests DISCOVERY_TIMEOUT 60)

# --- golden command-line tests -------------------------------------------------
# dgkit_cli_test(NAME <name> COMMAND <tool> <args...> [EXIT <code>] [STDOUT <file>]
#                [STDOUT_MATCH <regex>] [STDERR_MATCH <regex>])
# Runs the tool in a fresh work folder (${WORK}); fails on a different exit code, on any stderr
# unless STDERR_MATCH is given (which then must match), and on stdout differing from STDOUT.
set(DGKIT_CLI_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake)
# A test that runs a tool or subcommand this build left out (DGKIT_LEFT_OUT: "dgtrain",
# "dgalign map", ...) in COMMAND, SETUP or USES (text of a script it runs, with @BIN@ for the
# tools folder) is not added; configure reports how many were skipped.
set_property(GLOBAL PROPERTY DGKIT_CLI_SKIPPED 0)
function(dgkit_cli_test)
  cmake_parse_arguments(T "" "NAME;EXIT;STDOUT;STDOUT_MATCH;STDERR_MATCH;SETUP;USES" "COMMAND" ${ARGN})
  foreach(part IN LISTS DGKIT_LEFT_OUT)
    # the part's name followed by a word end (parts are plain names: no regex characters)
    if("${T_COMMAND} ${T_SETUP} ${T_USES} " MATCHES "@BIN@/${part}[ ;\"']")
      get_property(n GLOBAL PROPERTY DGKIT_CLI_SKIPPED)
      math(EXPR n "${n} + 1")
      set_property(GLOBAL PROPERTY DGKIT_CLI_SKIPPED ${n})
      return()
    endif()
  endforeach()
  if(NOT DEFINED T_EXIT)
    set(T_EXIT 0)
  endif()
  string(REPLACE ";" "@;@" cmd "${T_COMMAND}")  # list separator that survives -D
  add_test(NAME cli.${T_NAME}
    COMMAND ${CMAKE_COMMAND}
      "-DCMD=${cmd}" "-DEXIT=${T_EXIT}" "-DSTDOUT=${T_STDOUT}" "-DSTDOUT_MATCH=${T_STDOUT_MATCH}"
      "-DSTDERR_MATCH=${T_STDERR_MATCH}" "-DSETUP=${T_SETUP}"
      "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${T_NAME}"
      "-DSRC=${PROJECT_SOURCE_DIR}" "-DBIN=${PROJECT_BINARY_DIR}/tools"
      -P ${DGKIT_CLI_RUNNER})
endfunction()

include(cli/kitti.cmake)
include(cli/eval.cmake)
include(cli/eval_report.cmake)
include(cli/eval_gap_tags.cmake)  # dgeval plot gap and --tags/--by tag, against dgeval ade
include(cli/robotcar.cmake)
include(cli/raster.cmake)
include(cli/carla.cmake)
include(cli/comma2k19.cmake)
include(cli/bench2drive.cmake)
include(cli/nuscenes.cmake)
include(cli/align.cmake)
include(cli/synth.cmake)
include(cli/hardening.cmake)
include(cli/view.cmake)          # dgeval view: usage and data errors
include(cli/view_browser.cmake)  # dgeval view in headless chromium (playwright-core)
include(cli/view_mcap.cmake)     # dgeval view --mcap read back by @mcap/core
if(DGKIT_BUILD_TRAIN)
  include(train.cmake)  # dgkit_train_tests (torch) and the dgtrain CLI tests
endif()
include(cli/completion.cmake)  # bash completion of every tool
include(install.cmake)         # cmake --install, the downstream project, man pages, cpack
# The tree keeps the style of .clang-format (checked only with clang-format 14: other versions
# lay out some constructs differently).
find_program(DGKIT_CLANG_FORMAT NAMES clang-format-14)
if(DGKIT_CLANG_FORMAT)
  add_test(NAME lint.clang_format COMMAND sh ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
  set_tests_properties(lint.clang_format PROPERTIES ENVIRONMENT "CLANG_FORMAT=${DGKIT_CLANG_FORMAT}")
else()
  message(STATUS "dgkit: clang-format-14 not found: lint.clang_format left out")
endif()
# No test without an assertion (tests/lint/assertions.py: GoogleTest bodies and pytest functions,
# with the helpers they call). Runtime counts are the tests' own (e.g. the fuzz replays assert
# that they replayed at least one input).
find_program(DGKIT_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME lint.assertions COMMAND ${DGKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint/assertions.py ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.assertions PROPERTIES PASS_REGULAR_EXPRESSION ", 0 without an assertion")
get_property(_skipped GLOBAL PROPERTY DGKIT_CLI_SKIPPED)
if(_skipped GREATER 0)
  message(STATUS "dgkit: ${_skipped} command-line tests skipped: they run a tool or subcommand left out")
endif()

# --- the Python module: pytest, one ctest entry per file (tests/python/helpers.py) ----------
if(DGKIT_BUILD_PYTHON_MODULE)
  foreach(f dataset evaluate presets raster samples sources torch view)
    add_test(NAME python.${f}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
        --basetemp=${CMAKE_CURRENT_BINARY_DIR}/work/python-${f} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${f}.py)
    set_tests_properties(python.${f} PROPERTIES TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DGKIT_BIN=${CMAKE_BINARY_DIR}/tools;DGKIT_SRC=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1")
  endforeach()
  # `cmake --install --component python` into a fresh prefix gives a package that imports from
  # there (not from the build tree) with its help texts.
  set(_inst ${CMAKE_CURRENT_BINARY_DIR}/work/python-install)
  add_test(NAME python.install
    COMMAND sh -c "rm -rf '${_inst}' && ${CMAKE_COMMAND} --install '${CMAKE_BINARY_DIR}' --prefix '${_inst}' --component python > /dev/null && cd / && env -u PYTHONPATH PYTHONPATH='${_inst}/${DGKIT_PYTHON_INSTALL_DIR}' ${Python_EXECUTABLE} -c \"import dgkit, dgkit.raster, dgkit.torch; assert dgkit.__file__.startswith('${_inst}'), dgkit.__file__; assert 'validates' in dgkit.open_dataset.__doc__; print('installed', dgkit.__version__)\"")
  set_tests_properties(python.install PROPERTIES PASS_REGULAR_EXPRESSION "installed [0-9]+\\.[0-9]+")
endif()
