# Control allocation (paper eqs 24-32): weighted minimum-norm (OCA) and bound-constrained (OCA-box).
octane_add_sources(octane_formulations SOURCES
  src/allocation.cpp
)
