# dgkit::sample — the one definition of a training sample (torch-free): dgtrain's loader and
# the Python module build their tensors here. Route-map crops come from PNG sets or are
# rendered at load time (rasterize). Images are read by image.cpp: PNGs on libdeflate
# (png_decode.cpp), the rest by OpenCV.
add_library(dgkit_sample
  src/source.cpp
  src/batch.cpp
  src/draw.cpp
  src/live.cpp
  src/image.cpp
  src/png_decode.cpp)
add_library(dgkit::sample ALIAS dgkit_sample)
target_include_directories(dgkit_sample PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_sample
  PUBLIC dgkit::core dgkit::rasterize
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::DEFLATE $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_sample sample)
