octane_add_test(test_formulations_lqr
  SOURCES lqr_controller_test.cpp
  LIBS octane_formulations octane_models)
