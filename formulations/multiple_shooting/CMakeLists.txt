# Direct multiple shooting (octane/formulations/multiple_shooting.hpp): OCP -> NLP, and the
# nonlinear MPC controller built on it with Ipopt.
octane_add_sources(octane_formulations SOURCES
  src/multiple_shooting.cpp
)
