#include "tree_algorithms_impl.hpp"

namespace octane::models::multibody {

OCTANE_INSTANTIATE_TREE(double)

}  // namespace octane::models::multibody
