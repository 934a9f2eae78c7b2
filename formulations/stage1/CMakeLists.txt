# Stage 1 of the two-stage controller (paper eqs 18-23): the impedance law and the W-weighted
# pseudo-inverse IK, written in the SE(3) vocabulary of models/multibody/spatial.hpp.
octane_add_sources(octane_formulations SOURCES
  src/impedance.cpp
  src/weighted_ik.cpp
)
