#pragma once
/// @file
/// The rover system's actuator limits in controller settings, checked by one rule everywhere
/// (the two-stage controllers, the rover problem of the qLPV-NMPC and DMS): every joint torque
/// limit and the wheel torque limit is > 0, +inf meaning "unlimited", and NaN stands for the
/// model's value (RoverSystemParameters::joint_torque_limit, wheel_torque_limit).

#include <array>
#include <string>

#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {

/// Throws octane::Error "<owner>.joint_torque_limit[j]: expected a limit > 0 (+inf: unlimited,
/// NaN: the model's), got v" (likewise wheel_torque_limit).
void validateRoverLimits(const std::string& owner, const std::array<double, 7>& joint_torque_limit,
                         double wheel_torque_limit);
/// Replaces NaN entries by the model's limits.
void resolveRoverLimits(const RoverSystemParameters& parameters,
                        std::array<double, 7>& joint_torque_limit, double& wheel_torque_limit);

}  // namespace octane::experiments
