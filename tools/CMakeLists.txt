# Command-line tools: thin argv layers over the libraries.
add_library(dgkit_cli STATIC common/cli.cpp)
target_link_libraries(dgkit_cli PUBLIC dgkit::core CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE dgkit_warnings)

add_executable(dgconvert
  dgconvert/main.cpp
  dgconvert/command_kitti.cpp
  dgconvert/command_robotcar.cpp
  dgconvert/command_carla.cpp
  dgconvert/source_command.cpp
  dgconvert/command_validate.cpp)
target_link_libraries(dgconvert PRIVATE dgkit_cli dgkit::convert dgkit::rasterize dgkit_warnings)

add_executable(dgeval dgeval/main.cpp dgeval/command_plot.cpp dgeval/command_report.cpp
  dgeval/command_diagnose.cpp)
target_link_libraries(dgeval PRIVATE dgkit_cli dgkit::metrics dgkit_warnings)

add_executable(dgtrain dgtrain/main.cpp dgtrain/command_predict.cpp dgtrain/command_samples.cpp)
target_link_libraries(dgtrain PRIVATE dgkit_cli dgkit::train dgkit::metrics dgkit_warnings)

add_executable(dgraster
  dgraster/main.cpp
  dgraster/common.cpp
  dgraster/command_crop.cpp
  dgraster/command_batch.cpp
  dgraster/command_synth_drive.cpp)
target_link_libraries(dgraster PRIVATE dgkit_cli dgkit::rasterize TBB::tbb opencv_core opencv_imgcodecs
  dgkit_warnings)

install(TARGETS dgconvert dgeval dgraster dgtrain RUNTIME DESTINATION bin)

add_executable(dgalign dgalign/main.cpp dgalign/command_traj.cpp dgalign/command_map.cpp)
target_link_libraries(dgalign PRIVATE dgkit_cli dgkit::align dgkit::align_map dgkit::metrics dgkit_warnings)
install(TARGETS dgalign RUNTIME DESTINATION bin)

add_executable(dgsynth dgsynth/main.cpp dgsynth/command_generate.cpp)
target_link_libraries(dgsynth PRIVATE dgkit_cli dgkit::synth dgkit::convert dgkit::rasterize dgkit_warnings)
install(TARGETS dgsynth RUNTIME DESTINATION bin)
