# FindOsmium: libosmium (header-only) and protozero, with the libraries its readers need.
# Defines the imported target Osmium::Osmium (XML, PBF, bzip2/gzip, lz4 inside PBF) and
# Osmium_FOUND, Osmium_INCLUDE_DIR, Osmium_VERSION.
find_path(Osmium_INCLUDE_DIR osmium/version.hpp)
find_path(Protozero_INCLUDE_DIR protozero/version.hpp)
find_package(ZLIB QUIET)
find_package(EXPAT QUIET)
find_package(BZip2 QUIET)
find_package(Threads QUIET)
find_library(Osmium_LZ4_LIBRARY NAMES lz4)

if(Osmium_INCLUDE_DIR AND EXISTS "${Osmium_INCLUDE_DIR}/osmium/version.hpp")
  file(STRINGS "${Osmium_INCLUDE_DIR}/osmium/version.hpp" _osmium_v REGEX "define LIBOSMIUM_VERSION_STRING")
  string(REGEX REPLACE ".*\"([^\"]+)\".*" "\\1" Osmium_VERSION "${_osmium_v}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Osmium
  REQUIRED_VARS Osmium_INCLUDE_DIR Protozero_INCLUDE_DIR ZLIB_FOUND EXPAT_FOUND BZIP2_FOUND
    Threads_FOUND Osmium_LZ4_LIBRARY
  VERSION_VAR Osmium_VERSION)

if(Osmium_FOUND AND NOT TARGET Osmium::Osmium)
  add_library(Osmium::Osmium INTERFACE IMPORTED)
  set_target_properties(Osmium::Osmium PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${Osmium_INCLUDE_DIR};${Protozero_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "OSMIUM_WITH_LZ4"
    INTERFACE_LINK_LIBRARIES "ZLIB::ZLIB;EXPAT::EXPAT;BZip2::BZip2;Threads::Threads;${Osmium_LZ4_LIBRARY}")
endif()
mark_as_advanced(Osmium_INCLUDE_DIR Protozero_INCLUDE_DIR Osmium_LZ4_LIBRARY)
