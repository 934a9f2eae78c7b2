octane_add_test(test_formulations_multiple_shooting SOURCES multiple_shooting_test.cpp
  LIBS octane_formulations octane_models)
octane_add_test(test_formulations_cart_pole_mpc SOURCES cart_pole_mpc_test.cpp
  LIBS octane_formulations octane_models octane_experiments)
# DMS-Ipopt on the rover system: contact-wrench cost derivatives, builder, a small CVODES solve.
octane_add_test(test_formulations_rover_dms SOURCES rover_dms_test.cpp
  LIBS octane_formulations octane_models octane_experiments)
