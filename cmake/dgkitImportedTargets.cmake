# Imported targets for the dependencies whose CMake support defines variables, not targets
# (GeographicLib's find module, PCL's config) or whose target name is pkg-config's (cairo).
# Included by the build (CMakeLists.txt) and by the installed package (dgkitConfig.cmake) after
# the packages are found, so a static dgkit library's link interface names the same targets in
# both. Each is made only when its package was found.
if(GeographicLib_FOUND AND NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  target_include_directories(GeographicLib::GeographicLib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(GeographicLib::GeographicLib INTERFACE ${GeographicLib_LIBRARIES})
endif()

if(TARGET PkgConfig::CAIRO AND NOT TARGET Cairo::Cairo)
  add_library(Cairo::Cairo INTERFACE IMPORTED)
  target_link_libraries(Cairo::Cairo INTERFACE PkgConfig::CAIRO)
endif()

# PCL: the components dgkit uses (PCL_LIBRARIES also lists VTK/Qt targets; Debian links with
# --as-needed). Imported, so its headers are SYSTEM and our warnings skip them.
if(PCL_FOUND AND NOT TARGET PCL::PCL)
  add_library(PCL::PCL INTERFACE IMPORTED)
  target_include_directories(PCL::PCL INTERFACE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(PCL::PCL INTERFACE ${PCL_DEFINITIONS})
  target_link_libraries(PCL::PCL INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
    ${PCL_REGISTRATION_LIBRARIES})
endif()
