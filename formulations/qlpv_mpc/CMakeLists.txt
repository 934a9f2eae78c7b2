# The paper's qLPV-NMPC on the rover system (docs/qlpv_mpc.md): the LTV QP over the horizon from
# the exact quasi-LPV realisation at a scheduling trajectory, solved by the Riccati IPM and
# iterated on the scheduling; OCA-box as the documented fallback.
octane_add_sources(octane_formulations SOURCES
  src/rover_qlpv_mpc.cpp
)
