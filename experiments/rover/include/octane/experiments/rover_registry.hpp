#pragma once
/// @file
/// The paper's system in experiment files (docs/experiments.md "Rover experiments"):
///
/// @code
///   [model]      type = "rover_system"
///   [model.parameters]   any RoverSystemParameters key as a dotted TOML key, e.g.
///                        load.mass = 25.0, limits.joint3_torque = 300.0, stabilisation.frequency
///   [reference]  type = "rover_load": translation = [1.0, 0.5, 0.2], rotation_zyx_deg =
///                [20, 0, 5], move_duration = 8.0, hold_duration = 2.0, step = 1e-3, clik_gain
///   [[controllers]] type = "rover_two_stage", name, allocator = "ls" | "oca" | "oca_box",
///                [controllers.weights] contact_moment, contact_force, rover_force,
///                rover_moment, joint = [7 numbers]; [controllers.impedance] inertia, damping,
///                stiffness (scalars times I), feedforward; [controllers.ik] null_space_gain,
///                null_space_damping, singular_threshold, max_damping, rover_weight,
///                joint_weight; joint_torque_limit = [7], wheel_torque_limit
/// @endcode
///
/// Runs on "rover_system" are analysed by computeRoverSignals/roverMetrics (rover_analysis.hpp):
/// each run folder gets signals.csv and the metrics of system.md section 5 join the table's
/// columns. The model's actuator saturation (for [plant] saturate_inputs) clips each joint torque
/// to its limit and scales each rover wrench so that its largest minimum-norm wheel torque meets
/// the wheel limit.

#include "octane/experiments/registry.hpp"

namespace octane::experiments {

/// Adds the model "rover_system", the reference "rover_load", the controller
/// "rover_two_stage" and the rover analysis to a registry.
void addRoverTypes(ExperimentRegistry& registry);

}  // namespace octane::experiments
