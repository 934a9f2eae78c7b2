# Tests of the closed loop and experiment files (runner, metrics, tables, recorder, faults,
# experiment files, the plant simulator).
octane_add_test(test_experiments_harness
  SOURCES
    runner_test.cpp
    plant_faults_test.cpp
    experiment_faults_test.cpp
    metrics_test.cpp
    comparison_table_test.cpp
    config_test.cpp
    input_limits_test.cpp
    experiment_test.cpp
    recorder_test.cpp
    trajectory_file_test.cpp
    plugin_loader_test.cpp
  LIBS octane_experiments)
target_compile_definitions(test_experiments_harness PRIVATE
  OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_experiments_harness PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR}/..)
# The plug-in loader's refusals (the test program exports no octane symbols: loading a good
# plug-in is an error too); tests/experiments/cli loads them into the `octane` program.
add_subdirectory(plugins)
foreach(plugin IN LISTS OCTANE_TEST_PLUGINS)
  string(TOUPPER ${plugin} macro)
  target_compile_definitions(test_experiments_harness PRIVATE ${macro}="$<TARGET_FILE:${plugin}>")
endforeach()
add_dependencies(test_experiments_harness ${OCTANE_TEST_PLUGINS})
octane_add_test(test_plant_simulator SOURCES plant_simulator_test.cpp
  LIBS octane_experiments octane_models)
