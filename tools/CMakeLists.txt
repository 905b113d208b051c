# Command-line tools: thin argv layers over the libraries. A tool (or subcommand) whose library
# is left out by a DGKIT_WITH_* option is not built (the top-level CMakeLists.txt says so).
add_library(dgkit_cli STATIC common/cli.cpp common/completion.cpp)
target_link_libraries(dgkit_cli PUBLIC dgkit::core CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE dgkit_warnings)

# The map options of the tools that read a road map (--map, --strict-map, --map-cache).
add_library(dgkit_cli_map STATIC common/map_cli.cpp)
target_link_libraries(dgkit_cli_map PUBLIC dgkit_cli dgkit::map PRIVATE dgkit_warnings)

set(DGKIT_TOOLS "")  # what is installed, with a bash completion and a man page each

add_executable(dgconvert
  dgconvert/main.cpp
  dgconvert/command_kitti.cpp
  dgconvert/command_robotcar.cpp
  dgconvert/command_carla.cpp
  dgconvert/command_comma2k19.cpp
  dgconvert/command_bench2drive.cpp
  dgconvert/command_nuscenes.cpp
  dgconvert/source_command.cpp
  dgconvert/command_validate.cpp
  dgconvert/command_info.cpp)
target_link_libraries(dgconvert PRIVATE dgkit_cli dgkit::convert dgkit_warnings)
list(APPEND DGKIT_TOOLS dgconvert)
if(DGKIT_BUILD_RASTERIZE)  # validate checks route-map crop sets (packed ones included)
  target_link_libraries(dgconvert PRIVATE dgkit::rasterize)
  target_compile_definitions(dgconvert PRIVATE DGKIT_HAVE_RASTERIZE)
endif()

add_executable(dgeval dgeval/main.cpp dgeval/command_ade.cpp dgeval/command_compare.cpp dgeval/command_predict.cpp
  dgeval/command_plot.cpp dgeval/command_report.cpp dgeval/command_diagnose.cpp dgeval/command_view.cpp)
target_link_libraries(dgeval PRIVATE dgkit_cli dgkit::metrics dgkit::view dgkit_warnings)
list(APPEND DGKIT_TOOLS dgeval)

# dgalign traj needs dgkit::align only; dgalign map dgkit::align_map (PCL, map).
add_executable(dgalign dgalign/main.cpp dgalign/command_traj.cpp)
target_link_libraries(dgalign PRIVATE dgkit_cli dgkit::align dgkit::metrics dgkit_warnings)
if(DGKIT_BUILD_ALIGN_MAP)
  target_sources(dgalign PRIVATE dgalign/command_map.cpp)
  target_compile_definitions(dgalign PRIVATE DGKIT_HAVE_ALIGN_MAP)
  target_link_libraries(dgalign PRIVATE dgkit::align_map dgkit_cli_map)
endif()
list(APPEND DGKIT_TOOLS dgalign)

if(DGKIT_BUILD_TRAIN)
  add_executable(dgtrain dgtrain/main.cpp dgtrain/command_train.cpp dgtrain/command_predict.cpp dgtrain/command_info.cpp
    dgtrain/command_samples.cpp dgtrain/overrides.cpp dgtrain/seeds.cpp dgtrain/select.cpp)
  target_link_libraries(dgtrain PRIVATE dgkit_cli dgkit::train dgkit::metrics dgkit_warnings)
  list(APPEND DGKIT_TOOLS dgtrain)
endif()

if(DGKIT_BUILD_RASTERIZE)
  add_executable(dgraster
    dgraster/main.cpp
    dgraster/common.cpp
    dgraster/command_crop.cpp
    dgraster/command_batch.cpp
    dgraster/command_merge.cpp
    dgraster/command_synth_drive.cpp)
  target_link_libraries(dgraster PRIVATE dgkit_cli dgkit_cli_map dgkit::rasterize TBB::tbb opencv_core opencv_imgcodecs
    dgkit_warnings)
  list(APPEND DGKIT_TOOLS dgraster)

  add_executable(dgsynth dgsynth/main.cpp dgsynth/command_generate.cpp)
  target_link_libraries(dgsynth PRIVATE dgkit_cli dgkit_cli_map dgkit::synth dgkit::convert dgkit::rasterize dgkit_warnings)
  list(APPEND DGKIT_TOOLS dgsynth)
endif()

install(TARGETS ${DGKIT_TOOLS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)

# Bash completion, generated from each tool's CLI11 definition (`TOOL --completion bash`,
# common/completion.cpp) after the tool is linked, so it lists exactly what the tool parses.
set(DGKIT_COMPLETION_DIR ${PROJECT_BINARY_DIR}/completions)
set(_completions "")
foreach(t IN LISTS DGKIT_TOOLS)
  add_custom_command(OUTPUT ${DGKIT_COMPLETION_DIR}/${t}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${t}> -DOUT=${DGKIT_COMPLETION_DIR}/${t}
      -P ${PROJECT_SOURCE_DIR}/cmake/write_completion.cmake
    DEPENDS ${t} ${PROJECT_SOURCE_DIR}/cmake/write_completion.cmake
    COMMENT "bash completion of ${t}" VERBATIM)
  list(APPEND _completions ${DGKIT_COMPLETION_DIR}/${t})
endforeach()
add_custom_target(dgkit_completions ALL DEPENDS ${_completions})
install(FILES ${_completions} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions COMPONENT tools)
set(DGKIT_TOOLS ${DGKIT_TOOLS} PARENT_SCOPE)
set(DGKIT_COMPLETION_DIR ${DGKIT_COMPLETION_DIR} PARENT_SCOPE)
