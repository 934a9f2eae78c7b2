# octane::models — dynamics models. One sub-folder per family:
#   simple/      small textbook models (double integrator, cart-pole)
#   multibody/   spatial algebra, rigid-body algorithms, builders, mecanum wheels
#   validation/  problems with published optima (COPS 3.0 Goddard rocket and robot arm)
#   urdf/        robots from their URDF (its own target octane::urdf, the urdfdom adapter)
octane_add_library(models)
target_link_libraries(octane_models PUBLIC octane_core)
add_subdirectory(simple)
add_subdirectory(multibody)
add_subdirectory(validation)
add_subdirectory(urdf)
