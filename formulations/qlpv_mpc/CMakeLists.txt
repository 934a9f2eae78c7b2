# The quasi-LPV NMPC for any model (docs/qlpv_mpc.md): the LTV QP over the horizon from a
# quasi-LPV realisation (octane/core/qlpv.hpp) at a scheduling trajectory, solved by the Riccati
# IPM and iterated on the scheduling; an optional fallback controller.
octane_add_sources(octane_formulations SOURCES
  src/qlpv_mpc.cpp
)
