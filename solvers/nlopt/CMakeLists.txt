# NLopt adapter for the NLP interface, its own target octane::nlopt
# (octane/solvers/nlopt/nlopt_solver.hpp): SLSQP and COBYLA. NLopt is PRIVATE.
octane_add_library(nlopt SOURCES
  src/nlopt_solver.cpp
)
target_link_libraries(octane_nlopt PUBLIC octane_core PRIVATE NLopt::nlopt)
