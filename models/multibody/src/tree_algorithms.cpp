// The tree algorithms in double.
#include "octane/models/multibody/tree_algorithms_impl.hpp"

OCTANE_INSTANTIATE_TREE(double)
