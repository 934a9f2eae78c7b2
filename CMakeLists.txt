cmake_minimum_required(VERSION 3.25)
project(octane VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "A C++ research framework for optimal control")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OCTANE_BUILD_TESTS "Build the test suite" ON)
option(OCTANE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(OCTANE_BUILD_EXAMPLES "Build the example drivers in examples/" ON)
option(OCTANE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# Off by default so that binaries run on any x86-64. On, every octane target and everything that
# links it (tests, benchmarks, an installed driver) is compiled for this machine's CPU; the
# qLPV-NMPC step is about 1.5x faster (benchmarks/RESULTS.md).
option(OCTANE_NATIVE_ARCH "Compile for this machine's CPU (-march=native)" OFF)
set(OCTANE_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on every test's time limit (make sanitize: 4)")

include(GNUInstallDirs)
include(cmake/OctaneTargets.cmake)
include(cmake/OctaneDependencies.cmake)

add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(solvers)
add_subdirectory(formulations)
add_subdirectory(experiments)
if(OCTANE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# Umbrella target: everything a driver needs.
add_library(octane INTERFACE)
add_library(octane::octane ALIAS octane)
target_link_libraries(octane INTERFACE
  octane_core octane_models octane_urdf octane_solvers octane_sundials octane_ipopt octane_nlopt octane_sparse
  octane_formulations octane_experiments octane_rover)
set_target_properties(octane PROPERTIES EXPORT_NAME octane)

if(OCTANE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OCTANE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

include(cmake/OctaneInstall.cmake)
