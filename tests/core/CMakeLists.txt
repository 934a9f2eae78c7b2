octane_add_test(test_core
  SOURCES
    allocation_counter_test.cpp
    error_test.cpp
    controller_test.cpp
    autodiff_test.cpp
    cost_test.cpp
    constraint_test.cpp
    problem_test.cpp
    finite_difference_test.cpp
  LIBS octane_core octane_models)
octane_add_test(test_core_nlp SOURCES nlp_test.cpp LIBS octane_core octane_ipopt)
octane_add_test(test_rk4 SOURCES rk4_test.cpp LIBS octane_core)
octane_add_test(test_core_references SOURCES trajectory_reference_test.cpp
  LIBS octane_core octane_models)
