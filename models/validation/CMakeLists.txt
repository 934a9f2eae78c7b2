# Validation problems with published optima (COPS 3.0): Goddard rocket, robot arm.
octane_add_sources(octane_models SOURCES
  src/goddard_rocket.cpp
  src/robot_arm.cpp
  src/validation_problems.cpp
)
