#pragma once
/// @file
/// The load reference of docs/system.md section 3 (the grasp frames of section 1:
/// paper_constants.hpp).
///
/// From the nominal pose the load translates by `translation` and rotates by the ZYX Euler angles
/// `euler_zyx` (applied in the world frame on top of the nominal orientation), both scaled by the
/// quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t / move_duration; then it holds. Pose,
/// twist and acceleration are analytic and continuous (s', s'' vanish at both ends).

#include "octane/experiments/rover/paper_constants.hpp"
#include "octane/models/multibody/spatial.hpp"

namespace octane::experiments {

namespace mb = octane::models::multibody;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;
using mb::RigidMotion;

/// Settings of LoadReference; defaults are docs/system.md's.
struct LoadReferenceSettings {
  /// Nominal load pose: CoM at paperLoadPosition(), axes aligned with the world.
  mb::Transform<double> nominal{Matrix3::Identity(), paperLoadPosition()};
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

}  // namespace octane::experiments
