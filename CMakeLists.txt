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
include(cmake/OctanePlugin.cmake)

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

# What a plug-in is compiled with (cmake/OctanePlugin.cmake): octane's headers, the third-party
# headers they include and the flags that decide the ABI (-march=native in a native build); no
# octane library (the program that loads the plug-in has them).
add_library(octane_plugin_api INTERFACE)
add_library(octane::plugin_api ALIAS octane_plugin_api)
set_target_properties(octane_plugin_api PROPERTIES EXPORT_NAME plugin_api)
get_property(_octane_plugin_includes GLOBAL PROPERTY OCTANE_INCLUDE_DIRS)
target_include_directories(octane_plugin_api INTERFACE
  "$<BUILD_INTERFACE:${_octane_plugin_includes}>" $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(octane_plugin_api INTERFACE cxx_std_20)
target_link_libraries(octane_plugin_api INTERFACE Eigen3::Eigen nlohmann_json::nlohmann_json
                      toml11::toml11)
if(OCTANE_NATIVE_ARCH)
  target_compile_options(octane_plugin_api INTERFACE -march=native)
endif()

if(OCTANE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OCTANE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

include(cmake/OctaneInstall.cmake)
