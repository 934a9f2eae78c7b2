# SUNDIALS CVODES adapter, its own target octane::sundials: CvodeIntegrator (integration with
# forward sensitivities) and the cvodesIntegrator() factory. SUNDIALS stays behind this folder
# (PRIVATE; its headers are included by the .cpp only). CVODES also provides plain CVODE, so only
# cvodes is linked (linking cvode too would duplicate CVode* symbols).
octane_add_library(sundials SOURCES
  src/cvode_integrator.cpp
)
target_link_libraries(octane_sundials PUBLIC octane_core PRIVATE
  SUNDIALS::cvodes_shared
  SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared)
