#pragma once
/// @file
/// W-weighted pseudo-inverse inverse kinematics of stage 1 (paper eqs 21-23) for one mobile
/// manipulator with a 6 x n Jacobian J (for example n = 10: planar base rates and 7 joint rates):
///
///   J_W^+ = W^-1 J^T (J W^-1 J^T + lambda^2 I)^-1                      (eq 23, damped)
///   qdot  = J_W^+ xdot                                                  (eq 21)
///   qddot = J_W^+ (a - Jdot qdot) + k_N (I - J_W^+ J)(-qdot)           (eq 22 + damping term)
///
/// The null-space damping term (default k_N = 5) stops the self-motion drift of the literal eq 22
/// (erratum 5 of docs/system.md); `null_space_damping = false` removes it. lambda is zero while the
/// smallest singular value sigma of J W^-1/2 is at least `singular_threshold` = eps and rises as
/// lambda^2 = (1 - (sigma / eps)^2) max_damping^2 below it (damped least squares); both are
/// reported. Everything is computed by Cholesky factorisations, never by an explicit inverse.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "octane/core/types.hpp"

namespace octane::formulations {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Settings of WeightedPseudoInverseIk.
struct WeightedIkSettings {
  /// n x n symmetric positive definite weight; empty means the identity (docs/system.md's default).
  Matrix W;
  double null_space_gain = 5.0;      ///< k_N, 1/s (>= 0)
  bool null_space_damping = true;    ///< false: the paper's literal eq 22
  double singular_threshold = 0.05;  ///< eps (> 0): damping starts below this sigma
  double max_damping = 0.05;         ///< lambda at sigma = 0 (> 0)
  /// Throws octane::Error naming the first bad field (W must be n x n and SPD).
  void validate(Eigen::Index n) const;
};

/// Acceleration- and velocity-level weighted pseudo-inverse IK, sized for n coordinates.
class WeightedPseudoInverseIk {
 public:
  using JacobianCRef = Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>;

  WeightedPseudoInverseIk(Eigen::Index n, WeightedIkSettings settings = {});

  /// qddot from eq 22 with the damping term; J is 6 x n, qdot and qddot size n. No allocation.
  void accelerations(const JacobianCRef& J, const Vector6& Jdot_qdot, const Vector6& a,
                     const VectorCRef& qdot, VectorRef qddot);
  /// qdot = J_W^+ xdot (eq 21). No allocation.
  void velocities(const JacobianCRef& J, const Vector6& xdot, VectorRef qdot);

  /// lambda used in the last call (0 when J was well conditioned).
  double damping() const { return damping_; }
  /// Smallest singular value sigma of J W^-1/2 in the last call: exact when it is below
  /// singular_threshold (the damped region); otherwise singular_threshold itself, a certified
  /// lower bound (a Cholesky factorisation of J W^-1 J^T - eps^2 I proves sigma >= eps, which
  /// spares an eigen-decomposition per call).
  double smallestSingularValue() const { return sigma_min_; }
  Eigen::Index size() const { return n_; }
  const WeightedIkSettings& settings() const { return settings_; }

 private:
  void factor(const JacobianCRef& J);  // fills WinvJt_, U_llt_, damping

  Eigen::Index n_;
  WeightedIkSettings settings_;
  Eigen::LLT<Matrix> W_llt_;
  Vector W_inv_diagonal_;  // set when W is diagonal (the default): W^-1 J^T is a row scaling
  Eigen::Matrix<double, Eigen::Dynamic, 6> WinvJt_;
  Matrix6 U_;
  Eigen::SelfAdjointEigenSolver<Matrix6> eig_;
  Eigen::LLT<Matrix6> U_llt_;
  double damping_ = 0.0;
  double sigma_min_ = 0.0;
};

}  // namespace octane::formulations
