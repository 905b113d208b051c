# dgkit::convert — source readers (one per raw format) and the shared conversion pipeline.
add_library(dgkit_convert
  src/carla.cpp
  src/carla_recorder.cpp
  src/bench2drive.cpp
  src/nuscenes.cpp
  src/json_file.cpp
  src/map_pose.cpp
  src/comma2k19.cpp
  src/npy.cpp
  src/video.cpp
  src/video_frames.cpp
  src/frames.cpp
  src/images.cpp
  src/kitti.cpp
  src/pipeline.cpp
  src/staging.cpp
  src/robotcar.cpp
  src/robotcar_files.cpp)
add_library(dgkit::convert ALIAS dgkit_convert)
target_include_directories(dgkit_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# Bundled reference files (RobotCar SDK models/extrinsics): found in share/dgkit/ of an
# installed tool, else in the source tree (dgkit::find_data).
target_compile_definitions(dgkit_convert PRIVATE
  DGKIT_CONVERT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(dgkit_convert
  PUBLIC dgkit::core
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs TBB::tbb ZLIB::ZLIB nlohmann_json::nlohmann_json
    PkgConfig::FFMPEG GeographicLib::GeographicLib
    $<BUILD_INTERFACE:dgkit_warnings>)
dgkit_install_library(dgkit_convert convert)
install(DIRECTORY data/robotcar DESTINATION ${DGKIT_INSTALL_DATADIR} COMPONENT tools)
