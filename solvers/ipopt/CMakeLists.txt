# Ipopt adapter for the NLP interface, its own target octane::ipopt
# (octane/solvers/ipopt/ipopt_solver.hpp). Ipopt stays behind this folder: PRIVATE, its headers
# are included by the .cpp only.
octane_add_library(ipopt SOURCES
  src/ipopt_solver.cpp
)
target_link_libraries(octane_ipopt PUBLIC octane_core PRIVATE PkgConfig::IPOPT)
