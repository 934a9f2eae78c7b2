# octane::formulations — transcriptions that turn an optimal control problem into solver input
# and act as controllers in the closed loop. One sub-folder per formulation:
#   lqr/        linearisation + zero-order hold + Riccati (infinite or finite horizon)
#   allocation/ weighted minimum-norm control allocation (OCA) and its bound-constrained twin
#   stage1/     reference motion of two-stage controllers: load reference, impedance, weighted IK
#   multiple_shooting/ direct multiple shooting (RK4 or CVODES) as an NLP and an MPC controller
#   qlpv_mpc/   the quasi-LPV NMPC on any model (realisation, Riccati IPM, scheduling iteration)
octane_add_library(formulations)
target_link_libraries(octane_formulations PUBLIC octane_core octane_models octane_solvers)
add_subdirectory(lqr)
add_subdirectory(allocation)
add_subdirectory(stage1)
add_subdirectory(multiple_shooting)
add_subdirectory(qlpv_mpc)
