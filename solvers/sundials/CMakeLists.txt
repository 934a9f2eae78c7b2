# SUNDIALS CVODES adapter, its own target octane::sundials: CvodeIntegrator (integration with
# forward sensitivities) and the cvodesIntegrator() factory. SUNDIALS stays behind this folder
# (PRIVATE; its headers are included by the .cpp only). CVODES also provides plain CVODE, so only
# cvodes is linked (linking cvode too would duplicate CVode* symbols); no SuiteSparse solver (KLU)
# is linked. Without SUNDIALS (OCTANE_HAVE_SUNDIALS off: the package was not found, or
# -DOCTANE_WITH_SUNDIALS=OFF) the target is a stub with the same interface whose integrator and
# factory say that SUNDIALS is not available in this build.
if(OCTANE_HAVE_SUNDIALS)
  octane_add_library(sundials SOURCES
    src/cvode_integrator.cpp
    src/cvode_settings.cpp
  )
  target_link_libraries(octane_sundials PUBLIC octane_core PRIVATE
    SUNDIALS::cvodes_shared
    SUNDIALS::nvecserial_shared
    SUNDIALS::sunmatrixdense_shared
    SUNDIALS::sunlinsoldense_shared)
else()
  octane_add_library(sundials SOURCES
    src/cvode_settings.cpp
    src/cvode_unavailable.cpp
  )
  target_link_libraries(octane_sundials PUBLIC octane_core)
endif()
