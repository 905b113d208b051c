# `cpack -G DEB` in the build folder: two Debian packages of what this build made.
#   dgkit        the tools, their data files (share/dgkit), man pages and bash completions;
#                Depends from dpkg-shlibdeps on the executables (LibTorch, OpenCV, ...).
#   libdgkit-dev the static libraries, headers and the CMake package (find_package(dgkit));
#                Depends on dgkit and on the -dev packages of what the built libraries link.
# The Python module (install component `python`) is not packaged: `cmake --install BUILD
# --component python` installs it for the system's python3.
set(CPACK_PACKAGE_NAME dgkit)
set(CPACK_PACKAGE_VENDOR "dgkit")
set(CPACK_PACKAGE_CONTACT "dgkit maintainers <dgkit@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Toolkit for vision-based driving trajectory datasets across domains")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL tools dev)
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
  libopencv-dev libtbb-dev zlib1g-dev libcairo2-dev)
if(DGKIT_BUILD_RASTERIZE)
  list(APPEND _dev_depends libosmium2-dev libprotozero-dev libexpat1-dev libbz2-dev liblz4-dev libzstd-dev libcgal-dev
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
include(CPack)
