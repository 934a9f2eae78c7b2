# Spatial algebra, rigid-body algorithms on kinematic trees, builders and mecanum wheels
# (docs/multibody.md).
octane_add_sources(octane_models SOURCES
  src/kinematic_tree.cpp
  src/tree_algorithms.cpp
  src/tree_algorithms_autodiff.cpp
  src/builders.cpp
  src/mecanum.cpp
)
