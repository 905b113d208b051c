# dgkit::rasterize — route-map crops of dgkit::map's road graph: the road surface, the spatial
# index, coverage rasterisation, crop sets and batch runs. Heavy dependencies stay inside one
# translation unit each, behind narrow headers: CGAL (src/surface.cpp), Embree (src/scene.cpp).
add_library(dgkit_rasterize
  src/batch.cpp
  src/buffer.cpp
  src/coverage.cpp
  src/crop_pack.cpp
  src/crop_set.cpp
  src/embree_device.cpp
  src/batch_packed.cpp
  src/frames.cpp
  src/outline.cpp
  src/raster.cpp
  src/scene.cpp
  src/scene_tiles.cpp
  src/surface.cpp)
add_library(dgkit::rasterize ALIAS dgkit_rasterize)
target_include_directories(dgkit_rasterize PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(dgkit_rasterize
  PUBLIC dgkit::core dgkit::map nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::ZSTD ZLIB::ZLIB CGAL::CGAL embree TBB::tbb opencv_core opencv_imgproc opencv_imgcodecs
    $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_rasterize rasterize)
# CGAL wants -frounding-math only where it is used.
# -fno-sanitize=vptr (a no-op without -fsanitize): CGAL's arrangement DCEL downcasts its
# vertex, halfedge and face records, which UBSan's vptr check reports; suppressed, each of the
# millions of downcasts of the Oxford union still took the check's slow path (two syscalls),
# minutes per map in the asan preset. The rest of dgkit keeps the check.
set_source_files_properties(src/surface.cpp PROPERTIES COMPILE_OPTIONS
  "-Wno-conversion;-Wno-shadow;-fno-sanitize=vptr")
# The running sum of coverage differences is an OpenMP simd scan (no OpenMP runtime).
set_source_files_properties(src/coverage.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
