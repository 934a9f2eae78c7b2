# NLopt adapter for the NLP interface, its own target octane::nlopt
# (octane/solvers/nlopt/nlopt_solver.hpp): SLSQP and COBYLA. NLopt is PRIVATE. Without NLopt
# (OCTANE_HAVE_NLOPT off: the package was not found, or -DOCTANE_WITH_NLOPT=OFF) the target is a
# stub with the same interface whose solver says that NLopt is not available in this build.
if(OCTANE_HAVE_NLOPT)
  octane_add_library(nlopt SOURCES
    src/nlopt_settings.cpp
    src/nlopt_solver.cpp
  )
  target_link_libraries(octane_nlopt PUBLIC octane_core PRIVATE NLopt::nlopt)
else()
  octane_add_library(nlopt SOURCES
    src/nlopt_settings.cpp
    src/nlopt_unavailable.cpp
  )
  target_link_libraries(octane_nlopt PUBLIC octane_core)
endif()
