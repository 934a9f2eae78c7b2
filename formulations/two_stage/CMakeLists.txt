# The paper's two-stage controller on the rover system (docs/two_stage.md): stage 1 (impedance +
# weighted IK, reference states) and stage 2 (LS, OCA, OCA-box allocation) as closed-loop
# controllers.
octane_add_sources(octane_formulations SOURCES
  src/rover_stage1.cpp
  src/rover_allocation.cpp
)
