# The generic qLPV-NMPC on the double integrator and the cart-pole: QP mapping of every term
# kind, LinearisedQlpv, converged and RTI modes, fallbacks, no allocation, an injected QP backend
# (the sparse KKT one, linked here only).
octane_add_test(test_formulations_qlpv_mpc SOURCES qlpv_mpc_test.cpp
  LIBS octane_formulations octane_models octane_sparse)
