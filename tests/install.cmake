# The installed package (tests/install/check.sh): `cmake --install` into a fresh prefix (the
# install.prefix fixture), then a downstream project built against it, the installed dgconvert
# finding its RobotCar models, man pages, bash completions; and `cpack -G DEB`. Included from
# tests/CMakeLists.txt.
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/work/install-prefix)
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/install/check.sh)
add_test(NAME install.prefix
  COMMAND sh -c "rm -rf '${_prefix}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --prefix '${_prefix}' > /dev/null && ls '${_prefix}/bin'")
set_tests_properties(install.prefix PROPERTIES FIXTURES_SETUP dgkit_installed PASS_REGULAR_EXPRESSION "dgconvert")

set(_steps downstream robotcar-models completion)
if(DGKIT_MAN_PAGES)
  list(APPEND _steps man)
endif()
foreach(step IN LISTS _steps)
  add_test(NAME install.${step}
    COMMAND ${_check} ${step} ${_prefix} ${CMAKE_CURRENT_BINARY_DIR}/work/install-${step} ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.${step} PROPERTIES FIXTURES_REQUIRED dgkit_installed TIMEOUT 600)
endforeach()
if(CMAKE_CXX_COMPILER_LAUNCHER)  # the downstream build compiles like ours (ccache)
  set_tests_properties(install.downstream PROPERTIES ENVIRONMENT "CXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
endif()

add_test(NAME package.deb
  COMMAND ${_check} deb ${_prefix} ${CMAKE_CURRENT_BINARY_DIR}/work/package-deb ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(package.deb PROPERTIES TIMEOUT 900 RUN_SERIAL ON)
if(DGKIT_BUILD_PYTHON_MODULE)  # and python3-dgkit, imported from the unpacked package
  set_tests_properties(package.deb PROPERTIES ENVIRONMENT "PYDEB=1")
endif()
