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
///   [[controllers]] type = "rover_qlpv_nmpc" (the qLPV-NMPC, docs/qlpv_mpc.md), name,
///                horizon = 20, mode = "converged" | "rti", tolerance = 1e-6 (max change of the
///                predicted states between scheduling iterations), max_iterations = 10,
///                scheduling = "midpoint" | "start", terminal_scale = 100 (terminal weight / K),
///                dt (default: the experiment's), joint_torque_limit = [7], wheel_torque_limit;
///                [controllers.weights_K] rover_position, joint_position, rover_velocity,
///                joint_velocity (K, defaults 1e10, 1e10, 1e6, 1e6); [controllers.weights] H as for
///                rover_two_stage (Q_L, Q_R as QP outputs, rover wrench and torques as inputs);
///                [controllers.qp] max_iterations, tol_stationarity, tol_primal,
///                tol_complementarity (defaults 1e-6), warm_start, warm_start_push (1e-4),
///                try_unconstrained (true), try_active_set (true);
///                [controllers.impedance], [controllers.ik]:
///                stage 1 of the OCA-box fallback
/// @endcode
///
/// Runs on "rover_system" are analysed by computeRoverSignals/roverMetrics (rover_analysis.hpp):
/// each run folder gets signals.csv and the metrics of docs/system.md section 5 join the table's
/// columns. The model's actuator saturation (for [plant] saturate_inputs) clips each joint torque
/// to its limit and scales each rover wrench so that its largest minimum-norm wheel torque meets
/// the wheel limit.

#include "octane/experiments/harness/registry.hpp"

namespace octane::experiments {

/// Adds the model "rover_system", the reference "rover_load", the controllers
/// "rover_two_stage" and "rover_qlpv_nmpc" and the rover analysis to a registry.
void addRoverTypes(ExperimentRegistry& registry);

}  // namespace octane::experiments
