#include "tree_algorithms_impl.hpp"

namespace octane::models::multibody {

#define OCTANE_INSTANTIATE_TREE(S)                                                              \
  template struct TreeData<S>;                                                                  \
  template void forwardKinematics<S>(const KinematicTree&, TreeData<S>&,                        \
                                     const Eigen::Ref<const VecX<S>>&);                         \
  template void forwardKinematics<S>(const KinematicTree&, TreeData<S>&,                        \
                                     const Eigen::Ref<const VecX<S>>&,                          \
                                     const Eigen::Ref<const VecX<S>>&);                         \
  template Transform<S> framePose<S>(const KinematicTree&, const TreeData<S>&, int);            \
  template void frameJacobian<S>(const KinematicTree&, const TreeData<S>&, int,                 \
                                 Eigen::Ref<Eigen::Matrix<S, 6, Eigen::Dynamic>>);              \
  template Vec6<S> frameVelocity<S>(const KinematicTree&, const TreeData<S>&, int);             \
  template Vec6<S> frameJdotQdot<S>(const KinematicTree&, const TreeData<S>&, int);             \
  template void rnea<S>(const KinematicTree&, TreeData<S>&, const Eigen::Ref<const VecX<S>>&,   \
                        const Eigen::Ref<const VecX<S>>&, const Eigen::Ref<const VecX<S>>&);    \
  template void crba<S>(const KinematicTree&, TreeData<S>&, const Eigen::Ref<const VecX<S>>&);  \
  template void computeAllTerms<S>(const KinematicTree&, TreeData<S>&,                          \
                                   const Eigen::Ref<const VecX<S>>&,                            \
                                   const Eigen::Ref<const VecX<S>>&);

OCTANE_INSTANTIATE_TREE(double)
#undef OCTANE_INSTANTIATE_TREE

}  // namespace octane::models::multibody
