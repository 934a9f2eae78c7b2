#pragma once
/// @file
/// The load reference of docs/system.md section 3 and the grasp frames of section 1.
///
/// From the nominal pose the load translates by `translation` and rotates by the ZYX Euler angles
/// `euler_zyx` (applied in the world frame on top of the nominal orientation), both scaled by the
/// quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / move_duration; then it holds. Pose,
/// twist and acceleration are analytic and continuous (s', s'' vanish at both ends).

#include "octane/formulations/stage1/se3.hpp"

namespace octane::experiments {

using formulations::Matrix3;
using formulations::Pose;
using formulations::RigidMotion;
using formulations::Vector3;

/// Settings of LoadReference; defaults are docs/system.md's.
struct LoadReferenceSettings {
  /// Nominal load pose: CoM at (0, 0, 1.2), axes aligned with the world.
  Pose nominal{Matrix3::Identity(), Vector3(0.0, 0.0, 1.2)};
  Vector3 translation = Vector3(1.0, 0.5, 0.2);
  /// (yaw, pitch, roll) in radians: yaw 20 deg, roll 5 deg.
  Vector3 euler_zyx =
      Vector3(20.0 * 3.14159265358979323846 / 180.0, 0.0, 5.0 * 3.14159265358979323846 / 180.0);
  double move_duration = 8.0;  ///< T_move, s (> 0)
  double hold_duration = 2.0;  ///< hold after the move, s (>= 0)
  /// Throws octane::Error naming the first bad field.
  void validate() const;
};

/// Smooth point-to-point load reference.
class LoadReference {
 public:
  explicit LoadReference(LoadReferenceSettings settings = {});
  /// Reference at time t (before 0: the nominal pose at rest; after the move: the final pose at
  /// rest). Throws octane::Error for a non-finite t.
  void evaluate(double t, RigidMotion& out) const;
  /// move_duration + hold_duration (the length of a run).
  double duration() const { return settings_.move_duration + settings_.hold_duration; }
  const LoadReferenceSettings& settings() const { return settings_; }

 private:
  LoadReferenceSettings settings_;
};

/// Which end-effector.
enum class Arm { Left, Right };

/// Grasp frame of arm L or R in the load frame of the paper's two-arm scenario (docs/system.md
/// section 1): G_L at (0, -0.5, 0) with rotation vector (-0.261916, 0.013176, 1.400693)
/// (docs/system.md's printed rotation is not right-handed; see docs/multibody.md),
/// G_R = Rot_z(180 deg) G_L. A controller should take the grasps from its model's parameters; this
/// is the same default for model-free use and tests.
Pose paperGrasp(Arm arm);

}  // namespace octane::experiments
