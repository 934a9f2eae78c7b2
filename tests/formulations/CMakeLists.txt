add_subdirectory(lqr)
add_subdirectory(allocation)
add_subdirectory(stage1)
add_subdirectory(multiple_shooting)
add_subdirectory(qlpv_mpc)
# LQR, the qLPV-NMPC and DMS (Ipopt, NLopt) agree where they must (docs/architecture.md).
octane_add_test(test_formulations_equivalence SOURCES equivalence_test.cpp
  LIBS octane_formulations octane_models octane_ipopt octane_nlopt)
