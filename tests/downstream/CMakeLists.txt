# A project outside dgkit that uses the installed package (tests/install.cmake builds and runs
# it against `cmake --install` into a fresh prefix): find_package, two components, one file.
cmake_minimum_required(VERSION 3.25)
project(dgkit_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(dgkit 0.1 REQUIRED COMPONENTS core metrics)
add_executable(cv_ade main.cpp)
target_link_libraries(cv_ade PRIVATE dgkit::core dgkit::metrics)
