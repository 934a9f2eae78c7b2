octane_add_test(test_allocation
  SOURCES allocation_test.cpp
  LIBS octane_formulations octane_solvers octane_ipopt)
