# octane::rover — the paper's application (docs/paper.md), one folder and one target: the
# two-rover dual-arm system and its quasi-LPV realisation (docs/multibody.md, docs/qlpv.md), the
# paper's constants and load reference, the two-stage controllers (LS, OCA, OCA-box), the rover
# problem that the qLPV-NMPC and DMS share, their rover instances, the registry types and the
# domain analysis of rover runs (signals, metrics). Built on the generic layers,
# the harness and the built-in types' readers.
octane_add_library(rover SOURCES
  src/system_parameters.cpp
  src/arm.cpp
  src/system.cpp
  src/system_autodiff.cpp
  src/tree_algorithms_autodiff40.cpp
  src/system_derivatives.cpp
  src/qlpv.cpp
  src/load_reference.cpp
  src/limits.cpp
  src/stage1.cpp
  src/allocation.cpp
  src/problem.cpp
  src/qlpv_mpc.cpp
  src/dms.cpp
  src/analysis.cpp
  src/registry.cpp
)
target_link_libraries(octane_rover PUBLIC octane_harness octane_builtin octane_models
                      octane_formulations octane_solvers octane_sundials octane_ipopt)
