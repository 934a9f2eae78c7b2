# Direct multiple shooting (octane/formulations/multiple_shooting.hpp): OCP -> NLP, and the
# nonlinear MPC controller built on it with Ipopt.
octane_add_sources(octane_formulations SOURCES
  src/multiple_shooting.cpp
)
# The intervals of one evaluation are integrated on MultipleShootingSettings::threads threads.
target_link_libraries(octane_formulations PRIVATE OpenMP::OpenMP_CXX)
