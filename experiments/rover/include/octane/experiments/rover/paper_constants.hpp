#pragma once
/// @file
/// The paper's numbers that more than one part of the rover application uses, each written once
/// here (docs/system.md section 1): the load's nominal position and the grasp frames. The rover
/// system's parameters (system.hpp) and the load reference (load_reference.hpp) take their
/// defaults from these.

#include <Eigen/Core>

#include "octane/models/multibody/spatial.hpp"

namespace octane::experiments {

namespace mb = octane::models::multibody;

/// Which end-effector.
enum class Arm { Left, Right };

/// The load's centre of mass at the nominal configuration, world frame (its axes aligned with the
/// world's).
inline Eigen::Vector3d paperLoadPosition() { return {0.0, 0.0, 1.2}; }

/// Grasp frame of arm L or R in the load frame: G_L at (0, -0.5, 0) with the rotation vector
/// (-0.261916, 0.013176, 1.400693) (docs/system.md's printed rotation is not right-handed; see
/// docs/multibody.md, decisions), G_R = Rot_z(180 deg) G_L. A controller takes the grasps from
/// its model's parameters (RoverSystemParameters::grasp_L, grasp_R, by default these).
mb::Transform<double> paperGrasp(Arm arm);

}  // namespace octane::experiments
