# Install rules of the libraries and the CMake package `dgkit` (find_package(dgkit) gives
# dgkit::core ... dgkit::metrics, whichever were built). Install components: `dev` (static
# libraries, headers, CMake package), `tools` (executables, data files, man pages, completions;
# tools/CMakeLists.txt, docs/CMakeLists.txt) and `python` (python/CMakeLists.txt).
include(CMakePackageConfigHelpers)
set(DGKIT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/dgkit CACHE STRING
  "Install folder of dgkitConfig.cmake (relative to the prefix)")
set(DGKIT_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/dgkit)  # the data files the tools read
set_property(GLOBAL PROPERTY DGKIT_COMPONENTS "")

# dgkit_install_library(TARGET COMPONENT [HEADERS file...]): TARGET becomes dgkit::COMPONENT
# in the installed package (its own export file, so a user of dgkit::core never needs what
# dgkit::train links); its headers (default: every file under include/ of the current folder)
# go to include/. The package's config finds each component's dependencies
# (cmake/dgkitConfig.cmake.in).
function(dgkit_install_library target component)
  cmake_parse_arguments(A "" "" "HEADERS" ${ARGN})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${component})
  install(TARGETS ${target} EXPORT dgkit-${component}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(A_HEADERS)
    foreach(h IN LISTS A_HEADERS)
      get_filename_component(dir ${h} DIRECTORY)
      install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/include/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir}
        COMPONENT dev)
    endforeach()
  else()
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
  endif()
  install(EXPORT dgkit-${component} NAMESPACE dgkit:: FILE dgkit-${component}-targets.cmake
    DESTINATION ${DGKIT_INSTALL_CMAKEDIR} COMPONENT dev)
  set_property(GLOBAL APPEND PROPERTY DGKIT_COMPONENTS ${component})
endfunction()

# dgkit_install_package(): dgkitConfig.cmake, dgkitConfigVersion.cmake and the find modules the
# config uses. Called once, after every dgkit_install_library.
function(dgkit_install_package)
  get_property(DGKIT_COMPONENTS GLOBAL PROPERTY DGKIT_COMPONENTS)
  set(dir ${PROJECT_BINARY_DIR}/package)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/dgkitConfig.cmake.in ${dir}/dgkitConfig.cmake
    INSTALL_DESTINATION ${DGKIT_INSTALL_CMAKEDIR}
    PATH_VARS DGKIT_INSTALL_DATADIR CMAKE_INSTALL_INCLUDEDIR)
  # 0.x: a minor release may change the API.
  write_basic_package_version_file(${dir}/dgkitConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${dir}/dgkitConfig.cmake ${dir}/dgkitConfigVersion.cmake
    ${PROJECT_SOURCE_DIR}/cmake/dgkitImportedTargets.cmake ${PROJECT_SOURCE_DIR}/cmake/FindOsmium.cmake
    DESTINATION ${DGKIT_INSTALL_CMAKEDIR} COMPONENT dev)
endfunction()
