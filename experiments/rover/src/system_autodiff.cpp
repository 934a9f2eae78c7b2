#include "system_impl.hpp"

namespace octane::experiments {

template void RoverSystem::evaluateTerms<RoverAutoDiff>(
    const Eigen::Ref<const Eigen::Matrix<RoverAutoDiff, 40, 1>>&,
    RoverSystemTerms<RoverAutoDiff>&) const;
template void RoverSystem::evaluate<RoverAutoDiff>(
    const Eigen::Ref<const Eigen::Matrix<RoverAutoDiff, 40, 1>>&,
    const Eigen::Ref<const Eigen::Matrix<double, 20, 1>>&, RoverSystemTerms<RoverAutoDiff>&) const;

}  // namespace octane::experiments
