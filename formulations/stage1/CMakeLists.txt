# Stage 1 of the two-stage controller (paper eqs 18-23): SE(3) helpers, the impedance law
# and the W-weighted pseudo-inverse IK. Pure math on Eigen.
octane_add_sources(octane_formulations SOURCES
  src/se3.cpp
  src/impedance.cpp
  src/weighted_ik.cpp
)
