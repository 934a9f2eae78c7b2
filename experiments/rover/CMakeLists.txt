# The paper's application on the rover system (docs/paper.md): the two-stage controllers (LS, OCA,
# OCA-box), the rover problem that the qLPV-NMPC and DMS share, their rover instances, the
# registry types and the domain analysis of rover runs (signals, metrics).
octane_add_library(rover SOURCES
  src/rover_limits.cpp
  src/rover_stage1.cpp
  src/rover_allocation.cpp
  src/rover_problem.cpp
  src/rover_qlpv_mpc.cpp
  src/rover_dms.cpp
  src/rover_analysis.cpp
  src/rover_registry.cpp
)
target_link_libraries(octane_rover PUBLIC octane_harness octane_builtin octane_models
                      octane_formulations octane_solvers octane_sundials octane_ipopt)
