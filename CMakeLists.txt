cmake_minimum_required(VERSION 3.25)
project(tasc VERSION 0.1.0 DESCRIPTION "Constraint-based robot task specification: real-time control kernel"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code everywhere: the static libraries also go into the Python module.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TASC_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(TASC_BUILD_TESTS "Build the test suite" ON)
option(TASC_BUILD_BENCH "Build the benchmarks" ON)
option(TASC_BUILD_PYTHON "Build the Python module (Debian's pybind11 and /usr/bin/python3)" ON)
if(TASC_BUILD_TESTS AND NOT TASC_BUILD_PYTHON)
  message(FATAL_ERROR "the test suite tests the Python module: TASC_BUILD_TESTS=ON needs TASC_BUILD_PYTHON=ON")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TascWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

add_subdirectory(kernel)
add_subdirectory(hal)
# The simulated world room: the kernel's math and hal's interfaces, nothing of the loop.
add_subdirectory(kernel/sim)
add_subdirectory(tasks)
# The loop room: joins the kernel, the simulated world and the hardware (after tasks: its
# generated registry lists every compiled task).
add_subdirectory(kernel/loop)
add_subdirectory(bindings)

if(TASC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TASC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
include(TascInstall)
include(TascPackage)
