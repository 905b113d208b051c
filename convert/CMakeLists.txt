# dgkit::convert — source readers (one per raw format) and the shared conversion pipeline.
add_library(dgkit_convert
  src/kitti.cpp
  src/pipeline.cpp)
add_library(dgkit::convert ALIAS dgkit_convert)
target_include_directories(dgkit_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dgkit_convert
  PUBLIC dgkit::core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs TBB::tbb dgkit_warnings)
