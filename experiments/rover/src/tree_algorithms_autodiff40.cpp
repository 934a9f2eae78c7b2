// The tree algorithms in the rover system's 40-direction autodiff scalar (calcDiffByAutodiff):
// octane/models/multibody instantiates only double and its 20-direction chunk.
#include "octane/experiments/rover/system.hpp"
#include "octane/models/multibody/tree_algorithms_impl.hpp"

OCTANE_INSTANTIATE_TREE(octane::experiments::RoverAutoDiff)
