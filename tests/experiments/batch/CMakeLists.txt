# Tests of the batch layer: sweep files and --set axes, points, the resumable runner, the merged
# tables.
octane_add_test(test_experiments_batch SOURCES sweep_test.cpp sweep_limits_test.cpp LIBS octane_experiments)
target_include_directories(test_experiments_batch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
