cmake_minimum_required(VERSION 3.25)
project(dgkit VERSION 0.1.0 LANGUAGES CXX)

# Layer order (a lower layer never includes a higher one):
#   core -> convert, align, rasterize -> align_map (align + rasterize + PCL), sample, synth
#   -> train -> metrics -> tools, python
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The libraries also link into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DGKIT_WERROR "Treat warnings as errors" OFF)
option(DGKIT_BUILD_TESTS "Build the test suite" ON)
option(DGKIT_BUILD_BENCH "Build the benchmarks" ON)
option(DGKIT_BUILD_PYTHON "Build the Python module dgkit (pybind11-dev, python3-dev)" ON)
option(DGKIT_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments every target)" OFF)
if(DGKIT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake" /usr/share/cmake/geographiclib)

# Warnings for our own targets only (imported targets keep their flags).
add_library(dgkit_warnings INTERFACE)
target_compile_options(dgkit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${DGKIT_WERROR}>:-Werror>)

# --- dependencies, each found once here and linked by imported target ---------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(Osmium REQUIRED)   # cmake/FindOsmium.cmake
find_package(CGAL REQUIRED)
find_package(embree 3 REQUIRED)
# OpenDRIVE: pugixml parses the XML (rasterize's reader), PROJ turns the <geoReference> into
# WGS84 (core's georeference.cpp, shared by rasterize and convert).
find_package(pugixml REQUIRED)
find_package(PROJ REQUIRED CONFIG)  # libproj-dev: target PROJ::proj
# PCL: registration pulls features -> 2d, whose optional VTK (visualisation, unused here) drags in
# VTK's MPI targets and fails the generate step; we use no PCL visualisation, so skip VTK.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL REQUIRED COMPONENTS common kdtree search registration)
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
find_package(Torch REQUIRED)  # /usr/lib/x86_64-linux-gnu/cmake/Torch; link the `torch` target
find_package(PkgConfig REQUIRED)
if(DGKIT_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's interpreter, the one python3-numpy/-torch serve
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)  # pybind11-dev
endif()
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)  # libcairo2-dev: dgeval's PNG figures
add_library(Cairo::Cairo ALIAS PkgConfig::CAIRO)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)  # libzstd-dev: packed crop sets
find_package(ZLIB REQUIRED)  # crc32 of packed crops

# GeographicLib's find module defines variables, not a target: wrap it once.
add_library(dgkit_geographiclib INTERFACE)
target_include_directories(dgkit_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(dgkit_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
add_library(GeographicLib::GeographicLib ALIAS dgkit_geographiclib)

# PCL's config defines variables (and pulls VTK/Qt targets into PCL_LIBRARIES; Debian links
# with --as-needed): wrap the components we use once, SYSTEM so our warnings skip its headers.
# Linked only by dgkit::align_map (align/CMakeLists.txt): core and the rest never see PCL.
add_library(dgkit_pcl INTERFACE)
target_include_directories(dgkit_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_compile_definitions(dgkit_pcl INTERFACE ${PCL_DEFINITIONS})
target_link_libraries(dgkit_pcl INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
  ${PCL_REGISTRATION_LIBRARIES})
add_library(PCL::PCL ALIAS dgkit_pcl)

configure_file(core/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/dgkit/core/version.hpp" @ONLY)

add_subdirectory(core)
add_subdirectory(convert)
add_subdirectory(align)
add_subdirectory(rasterize)
add_subdirectory(sample)
add_subdirectory(synth)
add_subdirectory(train)
add_subdirectory(metrics)
add_subdirectory(tools)
if(DGKIT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(DGKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DGKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DGKIT_FUZZ)
  add_subdirectory(fuzz)
endif()
