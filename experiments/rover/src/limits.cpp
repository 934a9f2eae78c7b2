#include "octane/experiments/rover/limits.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::experiments {

namespace {
void check(const std::string& field, double v) {
  if (std::isnan(v) || v > 0.0) return;
  std::ostringstream os;
  os << field << ": expected a limit > 0 (+inf: unlimited, NaN: the model's), got " << v;
  throw Error(os.str());
}
}  // namespace

void validateRoverLimits(const std::string& owner, const std::array<double, 7>& joint_torque_limit,
                         double wheel_torque_limit) {
  for (std::size_t j = 0; j < joint_torque_limit.size(); ++j) {
    check(owner + ".joint_torque_limit[" + std::to_string(j) + "]", joint_torque_limit[j]);
  }
  check(owner + ".wheel_torque_limit", wheel_torque_limit);
}

void resolveRoverLimits(const RoverSystemParameters& parameters,
                        std::array<double, 7>& joint_torque_limit, double& wheel_torque_limit) {
  for (std::size_t j = 0; j < joint_torque_limit.size(); ++j) {
    if (std::isnan(joint_torque_limit[j])) joint_torque_limit[j] = parameters.joint_torque_limit[j];
  }
  if (std::isnan(wheel_torque_limit)) wheel_torque_limit = parameters.wheel_torque_limit;
}

}  // namespace octane::experiments
