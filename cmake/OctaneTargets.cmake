# Helpers shared by every octane target. No global flags: everything is set per target.

function(octane_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(OCTANE_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(OCTANE_NATIVE_ARCH)
    # g++ 12's own AVX-512 headers trip -Wmaybe-uninitialized, -Wuninitialized and
    # -Warray-bounds (known false positives in avx512fintrin.h, through Eigen's packet code: an
    # undefined vector its intrinsics start from, a 512-bit load on a fixed-size vector it never
    # reads past).
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized
                           -Wno-array-bounds)
  endif()
endfunction()

# octane_add_library(<folder-target> SOURCES ...)
# Creates octane_<name> with include root <folder>/include, exported as octane::<name>.
function(octane_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(octane_${name} ${ARG_SOURCES})
  add_library(octane::${name} ALIAS octane_${name})
  target_compile_features(octane_${name} PUBLIC cxx_std_20)
  set_target_properties(octane_${name} PROPERTIES
    EXPORT_NAME ${name}
    CXX_EXTENSIONS OFF
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(octane_${name} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_include_directories(octane_${name} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
    set_property(GLOBAL APPEND PROPERTY OCTANE_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
  octane_set_warnings(octane_${name})
  set_property(GLOBAL APPEND PROPERTY OCTANE_LIBRARIES octane_${name})
endfunction()

# octane_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable registered with CTest.
function(octane_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} octane_test_support GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES CXX_EXTENSIONS OFF)
  octane_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # Slower builds (the sanitizers' -O1) scale every test's time limit.
  math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * ${OCTANE_TEST_TIMEOUT_SCALE}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# octane_add_benchmark(<name> SOURCES ... LIBS ...): Google Benchmark binary whose smallest case
# also runs under CTest as a smoke test (label "benchmark-smoke").
function(octane_add_benchmark name)
  cmake_parse_arguments(ARG "" "SMOKE_FILTER" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES CXX_EXTENSIONS OFF)
  octane_set_warnings(${name})
  if(OCTANE_BUILD_TESTS)
    if(NOT ARG_SMOKE_FILTER)
      set(ARG_SMOKE_FILTER ".")
    endif()
    add_test(NAME ${name}.smoke
      COMMAND ${name} --benchmark_filter=${ARG_SMOKE_FILTER} --benchmark_min_time=0.001)
    set_tests_properties(${name}.smoke PROPERTIES LABELS benchmark-smoke TIMEOUT 300)
  endif()
endfunction()

# octane_add_sources(<library> SOURCES ...): a sub-folder (an adapter such as solvers/sundials, or a
# formulation such as formulations/lqr) adds its sources and its include/ root to a folder target.
function(octane_add_sources library)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  target_sources(${library} PRIVATE ${ARG_SOURCES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_include_directories(${library} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
    set_property(GLOBAL APPEND PROPERTY OCTANE_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
endfunction()
