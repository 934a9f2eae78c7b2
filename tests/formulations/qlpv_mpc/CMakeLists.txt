# The qLPV-NMPC on the rover system: fixed point, convergence, RTI, fallback, limits, allocation.
octane_add_test(test_qlpv_mpc
  SOURCES rover_qlpv_mpc_test.cpp
  LIBS octane_formulations)
