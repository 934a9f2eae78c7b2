#include "tree_algorithms_impl.hpp"

namespace octane::models::multibody {

OCTANE_INSTANTIATE_TREE(AutoDiff)

}  // namespace octane::models::multibody
