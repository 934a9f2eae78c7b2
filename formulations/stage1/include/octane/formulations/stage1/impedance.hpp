#pragma once
/// @file
/// Impedance law of stage 1 (paper eq 18) for one end-effector:
///
///   a_cmd = [a_d] + M^-1 ( B (v_d - v) + K e ),   e = ( log(R_d R^T) ; p_d - p ),
///
/// with twists and accelerations ordered (angular; linear) in the world frame. The bracketed
/// feed-forward reference acceleration a_d is on by default; the paper's literal eq 18 omits it
/// (erratum 4 of docs/system.md), which `feedforward = false` reproduces.

#include <Eigen/Cholesky>

#include "octane/models/multibody/spatial.hpp"

namespace octane::formulations {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using models::multibody::RigidMotion;
using models::multibody::Transform;

/// Settings of ImpedanceLaw; defaults are docs/system.md's (M = I, B = 20 I, K = 100 I).
struct ImpedanceSettings {
  Matrix6 M = Matrix6::Identity();
  Matrix6 B = 20.0 * Matrix6::Identity();
  Matrix6 K = 100.0 * Matrix6::Identity();
  /// Add the reference acceleration a_d (true, default) or use eq 18 literally (false).
  bool feedforward = true;
  /// Throws octane::Error unless M, B and K are finite, symmetric and positive definite.
  void validate() const;
};

/// Commanded end-effector acceleration from the desired motion and the measured pose and twist.
class ImpedanceLaw {
 public:
  explicit ImpedanceLaw(ImpedanceSettings settings = {});
  /// a_cmd as above; does not allocate.
  void commandedAcceleration(const RigidMotion& desired, const Transform<double>& actual,
                             const Vector6& actual_velocity, Vector6& a_cmd) const;
  /// e = (log(R_d R^T); p_d - p): rotation vector (world frame) and position error.
  static void poseError(const Transform<double>& desired, const Transform<double>& actual,
                        Vector6& error);
  const ImpedanceSettings& settings() const { return settings_; }

 private:
  ImpedanceSettings settings_;
  Eigen::LLT<Matrix6> M_llt_;
};

}  // namespace octane::formulations
