# Spatial algebra, rigid-body algorithms on kinematic trees, builders, and the paper's two-rover
# dual-arm system (docs/multibody.md).
octane_add_sources(octane_models SOURCES
  src/kinematic_tree.cpp
  src/tree_algorithms.cpp
  src/tree_algorithms_autodiff.cpp
  src/tree_algorithms_autodiff20.cpp
  src/builders.cpp
  src/mecanum.cpp
  src/rover_system_parameters.cpp
  src/rover_arm.cpp
  src/rover_system.cpp
  src/rover_system_autodiff.cpp
  src/rover_system_derivatives.cpp
  src/rover_qlpv.cpp
)
