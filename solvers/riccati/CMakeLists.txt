octane_add_sources(octane_solvers SOURCES
  src/riccati.cpp
)
