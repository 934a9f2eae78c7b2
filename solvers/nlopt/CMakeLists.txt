# NLopt adapter for the NLP interface (octane/solvers/nlopt/nlopt_solver.hpp): SLSQP and COBYLA.
octane_add_sources(octane_solvers SOURCES
  src/nlopt_solver.cpp
)
target_link_libraries(octane_solvers PRIVATE NLopt::nlopt)
