# The closed loop (plant interface and simulator, faults, runner, metrics, recorder, comparison
# tables) and the experiment files that describe it (TOML, the type registry, --set overrides,
# run attachments, progress). Knows no batch, records or built-in type.
octane_add_library(harness SOURCES
  src/metrics.cpp
  src/plant.cpp
  src/plant_faults.cpp
  src/plant_simulator.cpp
  src/runner.cpp
  src/run_metrics.cpp
  src/comparison_table.cpp
  src/recorder.cpp
  src/trajectory_file.cpp
  src/build_info.cpp
  src/config.cpp
  src/registry.cpp
  src/plugin_loader.cpp
  src/experiment.cpp
  src/simulated_plant.cpp
  src/files.cpp
  src/overrides.cpp
  src/progress.cpp
)
target_link_libraries(octane_harness PUBLIC octane_core octane_sundials nlohmann_json::nlohmann_json
                      toml11::toml11
                      # SHA-256 of files (files.hpp): point ids, file lists, plug-ins, programs.
                      # dlopen: plug-ins (plugin_loader.hpp).
                      PRIVATE OpenSSL::Crypto ${CMAKE_DL_LIBS})

# Build metadata recorded in every run: the git revision is taken at configure time ("unknown"
# outside a checkout; re-run CMake to refresh it).
set(OCTANE_GIT_REVISION "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    OUTPUT_VARIABLE _octane_rev OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _octane_rev_rc ERROR_QUIET)
  if(_octane_rev_rc EQUAL 0 AND _octane_rev)
    set(OCTANE_GIT_REVISION ${_octane_rev})
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD --
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE _octane_dirty ERROR_QUIET)
    if(NOT _octane_dirty EQUAL 0)
      string(APPEND OCTANE_GIT_REVISION "-dirty")
    endif()
  endif()
endif()
if(CMAKE_BUILD_TYPE)
  set(OCTANE_BUILD_TYPE_NAME ${CMAKE_BUILD_TYPE})
else()
  set(OCTANE_BUILD_TYPE_NAME "multi-config")
endif()
# The octane version for plug-ins' ABI stamps (plugin.hpp): a public header, installed with the
# others.
set(_octane_version_include ${CMAKE_CURRENT_BINARY_DIR}/generated_include)
configure_file(src/version.hpp.in
  ${_octane_version_include}/octane/experiments/harness/version.hpp @ONLY)
target_include_directories(octane_harness PUBLIC $<BUILD_INTERFACE:${_octane_version_include}>)
set_property(GLOBAL APPEND PROPERTY OCTANE_INCLUDE_DIRS ${_octane_version_include})
configure_file(src/build_info_config.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/octane/experiments/build_info_config.hpp @ONLY)
target_include_directories(octane_harness PRIVATE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
