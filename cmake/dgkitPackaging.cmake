# `cpack -G DEB` in the build folder: two Debian packages of what this build made.
#   dgkit        the tools, their data files (share/dgkit), man pages and bash completions;
#                Depends from dpkg-shlibdeps on the executables (LibTorch, OpenCV, ...).
#   libdgkit-dev the static libraries, headers and the CMake package (find_package(dgkit));
#                Depends on dgkit and on the -dev packages of what the built libraries link.
#   python3-dgkit  the Python module `dgkit` for Debian's python3 (/usr/lib/python3/dist-packages;
#                install component `pydeb`), when the build has it; Depends from dpkg-shlibdeps
#                on _dgkit's libraries, python3 of the version it was built for, python3-numpy.
# (`cmake --install BUILD --component python` installs the module for a prefix's python3.)
set(CPACK_PACKAGE_NAME dgkit)
set(CPACK_PACKAGE_VENDOR "dgkit")
set(CPACK_PACKAGE_CONTACT "dgkit maintainers <dgkit@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Toolkit for vision-based driving trajectory datasets across domains")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL tools dev)
if(DGKIT_BUILD_PYTHON_MODULE)
  list(APPEND CPACK_COMPONENTS_ALL pydeb)
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # <name>_<version>-<release>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")

set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME dgkit)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SECTION science)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SHLIBDEPS ON)
# Descriptions: one paragraph each, after the summary line (CPACK_PACKAGE_DESCRIPTION_SUMMARY).
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "The command-line tools: dgconvert (KITTI, RobotCar, CARLA raw logs to one dataset format), dgeval (metrics, cross-domain
tables, figures, reports), dgalign (trajectory and map alignment) and, when built with them,
dgraster (route-map crops), dgsynth (synthetic raw logs) and dgtrain (LibTorch training).")

# The -dev packages whose headers and CMake configs the installed dgkitConfig.cmake needs.
set(_dev_depends "dgkit (= ${PROJECT_VERSION}-${CPACK_DEBIAN_PACKAGE_RELEASE})" cmake pkg-config
  libeigen3-dev nlohmann-json3-dev libssl-dev libgeographiclib-dev libproj-dev libpugixml-dev
  libopencv-dev libtbb-dev zlib1g-dev libcairo2-dev libavformat-dev libavcodec-dev libavutil-dev libswscale-dev
  libosmium2-dev libprotozero-dev libexpat1-dev libbz2-dev liblz4-dev libdeflate-dev)  # dgkit::map, in every build
if(DGKIT_BUILD_RASTERIZE)
  list(APPEND _dev_depends libzstd-dev libcgal-dev
    libgmp-dev libmpfr-dev libembree-dev)
endif()
if(DGKIT_BUILD_ALIGN_MAP)
  list(APPEND _dev_depends libpcl-dev)
endif()
if(DGKIT_BUILD_TRAIN)
  list(APPEND _dev_depends libtorch-dev libgloo-dev)
endif()
list(JOIN _dev_depends ", " CPACK_DEBIAN_DEV_PACKAGE_DEPENDS)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libdgkit-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_COMPONENT_DEV_DESCRIPTION "The static libraries, their headers and the CMake package:
find_package(dgkit) gives dgkit::core, dgkit::convert, dgkit::align, dgkit::metrics and the other
libraries this build made.")
if(DGKIT_BUILD_PYTHON_MODULE)
  set(CPACK_DEBIAN_PYDEB_PACKAGE_NAME python3-dgkit)
  set(CPACK_DEBIAN_PYDEB_PACKAGE_SECTION python)
  set(CPACK_DEBIAN_PYDEB_PACKAGE_SHLIBDEPS ON)
  # _dgkit is built for one CPython ABI (cpython-3XY): the matching python3, and NumPy (its arrays).
  math(EXPR _py_next "${Python_VERSION_MINOR} + 1")
  set(CPACK_DEBIAN_PYDEB_PACKAGE_DEPENDS
    "python3 (>= ${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}), python3 (<< ${Python_VERSION_MAJOR}.${_py_next}), python3-numpy")
  set(CPACK_DEBIAN_PYDEB_PACKAGE_RECOMMENDS "python3-torch")  # dgkit.torch: TrajectoryDataset, samplers
  set(CPACK_COMPONENT_PYDEB_DESCRIPTION "The Python module dgkit: the dataset reader, futures, training samples, route-map crops
and metrics of the C++ libraries (dgkit, dgkit.raster), a PyTorch Dataset and samplers (dgkit.torch,
with python3-torch) and the viewer (dgkit.view).")
endif()
include(CPack)
