octane_add_test(test_dense_qp
  SOURCES dense_qp_solver_test.cpp
  LIBS octane_solvers octane_ipopt)
