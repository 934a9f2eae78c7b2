# Tests of the records layer: problem dumps (writing, reading, [dump]) and their replay.
octane_add_test(test_experiments_records SOURCES dump_test.cpp replay_test.cpp
  LIBS octane_experiments)
target_include_directories(test_experiments_records PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
