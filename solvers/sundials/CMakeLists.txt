# SUNDIALS CVODES adapter: CvodeIntegrator (integration with forward sensitivities). CVODES also
# provides plain CVODE, so only cvodes is linked (linking cvode too would duplicate CVode* symbols).
octane_add_sources(octane_solvers SOURCES
  src/cvode_integrator.cpp
)
target_link_libraries(octane_solvers PUBLIC
  SUNDIALS::cvodes_shared
  SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared)
