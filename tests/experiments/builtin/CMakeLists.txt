# Tests of the built-in types of experiment files: every generic formulation on the generic
# models, and the dms type's solver options.
octane_add_test(test_experiments_builtin SOURCES generic_types_test.cpp LIBS octane_experiments)
target_compile_definitions(test_experiments_builtin PRIVATE
  OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_experiments_builtin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
octane_add_test(test_dms_solver_options SOURCES dms_solver_options_test.cpp LIBS octane_experiments)
target_include_directories(test_dms_solver_options PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
octane_add_test(test_experiments_references SOURCES references_test.cpp LIBS octane_experiments)
target_compile_definitions(test_experiments_references PRIVATE
  OCTANE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(test_experiments_references PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
