#include "tree_algorithms_impl.hpp"

namespace octane::models::multibody {

OCTANE_INSTANTIATE_TREE(TreeAutoDiff)

}  // namespace octane::models::multibody
