octane_add_test(test_solvers_riccati
  SOURCES riccati_test.cpp
  LIBS octane_solvers)
