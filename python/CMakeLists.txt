# The Python module `dgkit` (pybind11): the dataset reader, futures, training samples, route
# maps and metrics of the C++ libraries, so Python and the tools cannot disagree.
# Built into ${CMAKE_BINARY_DIR}/python/dgkit/ (PYTHONPATH=build/release/python) and installed
# into the system Python's path by `cmake --install`.
# Python and pybind11 are found in the top-level CMakeLists.txt (the tests use the interpreter too).
set(DGKIT_PY_DIR ${CMAKE_BINARY_DIR}/python/dgkit)
pybind11_add_module(dgkit_python MODULE
  src/module.cpp
  src/py_dataset.cpp
  src/py_samples.cpp
  src/samples_options.cpp
  src/py_raster.cpp
  src/py_metrics.cpp
  src/py_view.cpp)
set_target_properties(dgkit_python PROPERTIES OUTPUT_NAME _dgkit LIBRARY_OUTPUT_DIRECTORY ${DGKIT_PY_DIR})
target_link_libraries(dgkit_python PRIVATE dgkit::core dgkit::sample dgkit::train_options dgkit::rasterize
  dgkit::metrics dgkit::view opencv_core opencv_imgproc opencv_imgcodecs dgkit_warnings)
target_compile_definitions(dgkit_python PRIVATE DGKIT_PY_VERSION="${PROJECT_VERSION}")

set(DGKIT_PY_FILES dgkit/__init__.py dgkit/raster.py dgkit/torch.py dgkit/viewer.py)
foreach(f ${DGKIT_PY_FILES})
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

# Where `cmake --install` puts the package: Debian's interpreter reads
# PREFIX/lib/python3/dist-packages for PREFIX=/usr and PREFIX/lib/python3.X/dist-packages for
# /usr/local.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_py_default lib/python3/dist-packages)
else()
  set(_py_default lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
set(DGKIT_PYTHON_INSTALL_DIR ${_py_default} CACHE STRING "Install folder of the Python package (relative to the prefix)")
install(TARGETS dgkit_python LIBRARY DESTINATION ${DGKIT_PYTHON_INSTALL_DIR}/dgkit COMPONENT python)
foreach(f ${DGKIT_PY_FILES})
  install(FILES ${f} DESTINATION ${DGKIT_PYTHON_INSTALL_DIR}/dgkit COMPONENT python)
endforeach()

# The same package for the Debian package python3-dgkit (cmake/dgkitPackaging.cmake): always in
# /usr/lib/python3/dist-packages, where Debian's python3 looks, whatever CMAKE_INSTALL_PREFIX is.
# EXCLUDE_FROM_ALL: only cpack (which installs its components one by one) puts it anywhere.
install(TARGETS dgkit_python LIBRARY DESTINATION lib/python3/dist-packages/dgkit COMPONENT pydeb EXCLUDE_FROM_ALL)
foreach(f ${DGKIT_PY_FILES})
  install(FILES ${f} DESTINATION lib/python3/dist-packages/dgkit COMPONENT pydeb EXCLUDE_FROM_ALL)
endforeach()
