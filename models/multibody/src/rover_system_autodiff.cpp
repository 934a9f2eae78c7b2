#include "rover_system_impl.hpp"

namespace octane::models::multibody {

template void RoverSystem::evaluateTerms<AutoDiff>(
    const Eigen::Ref<const Eigen::Matrix<AutoDiff, 40, 1>>&, RoverSystemTerms<AutoDiff>&) const;
template void RoverSystem::evaluate<AutoDiff>(
    const Eigen::Ref<const Eigen::Matrix<AutoDiff, 40, 1>>&,
    const Eigen::Ref<const Eigen::Matrix<double, 20, 1>>&, RoverSystemTerms<AutoDiff>&) const;

}  // namespace octane::models::multibody
