# End-to-end tests of the `octane` program (run as a child process).
octane_add_test(test_experiments_cli SOURCES cli_test.cpp sweep_cli_test.cpp LIBS octane_experiments)
add_dependencies(test_experiments_cli octane_cli)
target_compile_definitions(test_experiments_cli PRIVATE OCTANE_CLI="$<TARGET_FILE:octane_cli>")
target_include_directories(test_experiments_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/experiments/harness)
target_compile_definitions(test_experiments_cli PRIVATE OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

