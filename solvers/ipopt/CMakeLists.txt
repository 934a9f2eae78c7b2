# Ipopt adapter for the NLP interface (octane/solvers/ipopt/ipopt_solver.hpp). Ipopt stays behind
# this folder: its headers are included by the .cpp only.
octane_add_sources(octane_solvers SOURCES
  src/ipopt_solver.cpp
)
target_link_libraries(octane_solvers PRIVATE PkgConfig::IPOPT)
