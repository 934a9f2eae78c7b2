octane_add_test(test_two_stage
  SOURCES two_stage_test.cpp
  LIBS octane_formulations octane_solvers)
