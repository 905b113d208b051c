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

# Warnings for our own targets only (imported targets keep their flags). Libraries link it as
# $<BUILD_INTERFACE:dgkit_warnings>: it is not part of the installed package.
add_library(dgkit_warnings INTERFACE)
target_compile_options(dgkit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${DGKIT_WERROR}>:-Werror>)

# --- heavy dependencies at the edge -------------------------------------------
# Each option is ON by default (the full build); OFF leaves out the parts that need the package
# and never looks for it. core, convert, align, map (the road graph) and metrics, with dgconvert,
# `dgalign traj` and dgeval, need none of them; `dgalign map` needs PCL only.
option(DGKIT_WITH_TORCH "LibTorch (libtorch-dev): dgkit::train, dgtrain" ON)
option(DGKIT_WITH_PCL "PCL (libpcl-dev): dgkit::align_map, dgalign map" ON)
option(DGKIT_WITH_CGAL "CGAL (libcgal-dev): road surfaces of dgkit::rasterize and what builds on it" ON)
option(DGKIT_WITH_EMBREE "Embree 3 (libembree-dev): spatial queries of dgkit::rasterize, dgsynth's renderer" ON)

# What each part needs; a part whose needs are not met is left out, and configure says why.
set(DGKIT_BUILD_RASTERIZE OFF)
set(DGKIT_BUILD_ALIGN_MAP OFF)
set(DGKIT_BUILD_TRAIN OFF)
set(_dgkit_no_rasterize "")
if(NOT DGKIT_WITH_CGAL)
  list(APPEND _dgkit_no_rasterize DGKIT_WITH_CGAL)
endif()
if(NOT DGKIT_WITH_EMBREE)
  list(APPEND _dgkit_no_rasterize DGKIT_WITH_EMBREE)
endif()
list(JOIN _dgkit_no_rasterize " and " _dgkit_no_rasterize)
if(_dgkit_no_rasterize STREQUAL "")
  set(DGKIT_BUILD_RASTERIZE ON)
endif()
set(_dgkit_no_align_map "")
if(NOT DGKIT_WITH_PCL)
  set(_dgkit_no_align_map "DGKIT_WITH_PCL is OFF")
else()
  set(DGKIT_BUILD_ALIGN_MAP ON)  # on dgkit::map, which every build has
endif()
set(_dgkit_no_train "")
if(NOT DGKIT_WITH_TORCH)
  set(_dgkit_no_train "DGKIT_WITH_TORCH is OFF")
elseif(NOT DGKIT_BUILD_RASTERIZE)
  set(_dgkit_no_train "its samples need dgkit::sample on dgkit::rasterize (${_dgkit_no_rasterize} OFF)")
else()
  set(DGKIT_BUILD_TRAIN ON)
endif()
set(DGKIT_BUILD_PYTHON_MODULE ${DGKIT_BUILD_PYTHON})
if(DGKIT_BUILD_PYTHON AND NOT DGKIT_BUILD_RASTERIZE)
  set(DGKIT_BUILD_PYTHON_MODULE OFF)
endif()

# dgkit_left_out(REASON PART...): one configure line per reason, and DGKIT_LEFT_OUT, the parts
# (targets, tools, "tool subcommand") the tests skip what needs (tests/CMakeLists.txt).
set(DGKIT_LEFT_OUT "")
function(dgkit_left_out reason)
  list(JOIN ARGN ", " parts)
  message(STATUS "dgkit: left out: ${parts}: ${reason}")
  set(DGKIT_LEFT_OUT ${DGKIT_LEFT_OUT} ${ARGN} PARENT_SCOPE)
endfunction()
if(NOT DGKIT_BUILD_RASTERIZE)
  dgkit_left_out("${_dgkit_no_rasterize} OFF (road surfaces need CGAL; the spatial index and dgsynth's renderer Embree)"
    dgkit::rasterize dgkit::sample dgkit::train_options dgkit::synth dgraster dgsynth)
endif()
if(NOT DGKIT_BUILD_ALIGN_MAP)
  dgkit_left_out("${_dgkit_no_align_map}" dgkit::align_map "dgalign map")
endif()
if(NOT DGKIT_BUILD_TRAIN)
  dgkit_left_out("${_dgkit_no_train}" dgkit::train dgtrain)
endif()
if(DGKIT_BUILD_PYTHON AND NOT DGKIT_BUILD_PYTHON_MODULE)
  dgkit_left_out("it wraps dgkit::sample and dgkit::rasterize (${_dgkit_no_rasterize} OFF)" "the Python module dgkit")
endif()

# dgkit_require(PKG OPTION HINT ARGS...): find_package(PKG ARGS...) for a part OPTION enables;
# a missing package stops configure with what to install or which option turns the part off.
macro(dgkit_require pkg option hint)
  find_package(${pkg} ${ARGN})
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "dgkit: ${pkg} not found (${hint}): install it (scripts/install-deps.sh) "
      "or configure with -D${option}=OFF to build without the parts that need it")
  endif()
endmacro()

# --- dependencies, each found once here and linked by imported target ---------
# The dependency-free layers (core, convert, align, metrics) and the tools' CLI.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # .json.gz measurement logs (CARLA, convert)
# OpenDRIVE: pugixml parses the XML (rasterize's reader), PROJ turns the <geoReference> into
# WGS84 (core's georeference.cpp, shared by rasterize and convert).
find_package(pugixml REQUIRED)
find_package(PROJ REQUIRED CONFIG)  # libproj-dev: target PROJ::proj
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)  # libcairo2-dev: dgeval's PNG figures
# FFmpeg (libavformat-dev, libavcodec-dev, libswscale-dev): convert's video decoding (comma2k19's
# video.hevc). Light: OpenCV's videoio already pulls in their runtime libraries.
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET GLOBAL libavformat libavcodec libavutil libswscale)
find_package(Osmium REQUIRED)  # cmake/FindOsmium.cmake: dgkit::map's OpenStreetMap reader
# libdeflate-dev: dgkit::map's PBF blobs and dgkit::sample's PNG decoder.
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET GLOBAL libdeflate)
# Only for the parts their options enable (each find_package inside its option).
if(DGKIT_BUILD_RASTERIZE)
  pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)  # libzstd-dev: packed crop sets
  dgkit_require(CGAL DGKIT_WITH_CGAL "libcgal-dev")
  dgkit_require(embree DGKIT_WITH_EMBREE "libembree-dev" 3)
endif()
if(DGKIT_BUILD_ALIGN_MAP)
  # PCL: registration pulls features -> 2d, whose optional VTK (visualisation, unused here) drags in
  # VTK's MPI targets and fails the generate step; we use no PCL visualisation, so skip VTK.
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
  dgkit_require(PCL DGKIT_WITH_PCL "libpcl-dev" COMPONENTS common kdtree search registration)
  unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
endif()
if(DGKIT_BUILD_TRAIN)
  # /usr/lib/x86_64-linux-gnu/cmake/Torch; link the `torch` target
  dgkit_require(Torch DGKIT_WITH_TORCH "libtorch-dev, with libgloo-dev")
endif()
if(DGKIT_BUILD_PYTHON_MODULE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's interpreter, the one python3-numpy/-torch serve
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)  # pybind11-dev
endif()
# GeographicLib::GeographicLib, Cairo::Cairo, PCL::PCL (the installed package makes the same).
include(dgkitImportedTargets)

configure_file(core/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/dgkit/core/version.hpp" @ONLY)

include(GNUInstallDirs)
include(dgkitInstall)  # dgkit_install_library(): headers, static library, CMake package component

add_subdirectory(core)
add_subdirectory(convert)
add_subdirectory(map)    # the road graph: OSM and OpenDRIVE readers, routes, the graph cache
add_subdirectory(align)  # dgkit::align_map (PCL, on map) inside, when DGKIT_BUILD_ALIGN_MAP
if(DGKIT_BUILD_RASTERIZE)
  add_subdirectory(rasterize)
  add_subdirectory(sample)
  add_subdirectory(synth)
endif()
if(DGKIT_BUILD_RASTERIZE)
  add_subdirectory(train)  # dgkit::train_options always, dgkit::train (LibTorch) with DGKIT_BUILD_TRAIN
endif()
add_subdirectory(metrics)
add_subdirectory(view)     # dgeval view: the HTML viewer and the MCAP export
add_subdirectory(tools)
add_subdirectory(docs)  # man pages (pandoc)
if(DGKIT_BUILD_PYTHON_MODULE)
  add_subdirectory(python)
endif()
dgkit_install_package()  # dgkitConfig.cmake, dgkitConfigVersion.cmake (cmake/dgkitInstall.cmake)
include(dgkitPackaging)  # cpack -G DEB (cmake/dgkitPackaging.cmake)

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
