octane_add_test(test_models_validation SOURCES validation_models_test.cpp LIBS octane_models)
# Five problems with exactly known optima in the problem API (docs/published_problems.md).
octane_add_test(test_published_problems SOURCES published_problems_test.cpp
  LIBS octane_formulations octane_models octane_ipopt)
