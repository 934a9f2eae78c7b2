octane_add_test(test_stage1
  SOURCES stage1_test.cpp
  LIBS octane_formulations)
