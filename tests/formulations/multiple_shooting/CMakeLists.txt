octane_add_test(test_formulations_multiple_shooting SOURCES multiple_shooting_test.cpp
  LIBS octane_formulations octane_models octane_ipopt octane_nlopt octane_sundials)
octane_add_test(test_formulations_cart_pole_mpc SOURCES cart_pole_mpc_test.cpp
  LIBS octane_formulations octane_models octane_experiments)
# Continuous-time terms (Lagrange, Mayer, integral constraints, free final time, mesh
# continuation) and a user model written once on a templated scalar.
octane_add_test(test_formulations_continuous_time SOURCES continuous_time_test.cpp
  LIBS octane_formulations octane_models octane_ipopt octane_nlopt)
octane_add_test(test_formulations_user_model SOURCES user_model_test.cpp
  LIBS octane_formulations octane_models octane_ipopt octane_nlopt)
