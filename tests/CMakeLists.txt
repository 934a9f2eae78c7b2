# Tests mirror the source tree: tests/core, tests/models, tests/solvers, tests/formulations,
# tests/experiments; tests/conformance runs every model, cost and constraint through the shared
# derivative and allocation checks; tests/install builds an external driver against the
# installed package; tests/style checks the formatting and the include graph; tests/support holds
# the shared test helpers.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(octane_test_support STATIC support/allocation_counter.cpp)
target_include_directories(octane_test_support PUBLIC support/include)
target_compile_features(octane_test_support PUBLIC cxx_std_20)
octane_set_warnings(octane_test_support)

add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(solvers)
add_subdirectory(formulations)
add_subdirectory(experiments)
add_subdirectory(conformance)
add_subdirectory(install)
add_subdirectory(scripts)
add_subdirectory(fuzz)
add_subdirectory(style)
