# The paper's domain analysis of rover runs: contact and squeeze wrenches, wheel torques and
# angles, load tracking error, actuator-limit violations (rover_analysis.hpp).
octane_add_sources(octane_experiments SOURCES
  src/rover_analysis.cpp
  src/rover_registry.cpp
)
