// The tree algorithms in the library's autodiff scalar, AutoDiffScalarN<kTreeAutoDiffChunk>.
#include "octane/core/autodiff.hpp"
#include "octane/models/multibody/tree_algorithms_impl.hpp"

OCTANE_INSTANTIATE_TREE(octane::AutoDiffScalarN<octane::models::multibody::kTreeAutoDiffChunk>)
