# The project build_without_adapter.sh configures: octane itself (OCTANE_SOURCE_DIR, with the
# options given, one adapter switched off) and the check program of that adapter,
# tests/solvers/<OCTANE_ADAPTER>/unavailable_check.cpp, linked against its stub. Building the
# target unavailable_check builds only the octane libraries the stub needs.
cmake_minimum_required(VERSION 3.25)
project(octane_without_adapter LANGUAGES C CXX)
add_subdirectory(${OCTANE_SOURCE_DIR} octane)
add_executable(unavailable_check
  ${OCTANE_SOURCE_DIR}/tests/solvers/${OCTANE_ADAPTER}/unavailable_check.cpp)
target_include_directories(unavailable_check PRIVATE ${OCTANE_SOURCE_DIR}/tests/solvers)
target_link_libraries(unavailable_check PRIVATE octane::${OCTANE_ADAPTER})
set_target_properties(unavailable_check PROPERTIES CXX_EXTENSIONS OFF)
octane_set_warnings(unavailable_check)
