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
target_link_libraries(dgconvert PRIVATE dgkit_cli dgkit::convert dgkit_warnings)

add_executable(dgeval dgeval/main.cpp)
target_link_libraries(dgeval PRIVATE dgkit_cli dgkit::metrics dgkit_warnings)

install(TARGETS dgconvert dgeval RUNTIME DESTINATION bin)
