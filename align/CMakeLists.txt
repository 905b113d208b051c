# dgkit::align — trajectory association, alignment (Umeyama via Eigen) and APE/RPE.
# Depends on dgkit::core and Eigen only (the PCL map half of issue 5 is not here yet).
add_library(dgkit_align
  src/traj.cpp
  src/traj_io.cpp)
add_library(dgkit::align ALIAS dgkit_align)
target_include_directories(dgkit_align PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dgkit_align
  PUBLIC dgkit::core Eigen3::Eigen
  PRIVATE dgkit_warnings)
