# octane::models — dynamics models. One sub-folder per family:
#   simple/     small textbook models (double integrator, cart-pole)
octane_add_library(models)
target_link_libraries(octane_models PUBLIC octane_core)
add_subdirectory(simple)
