#pragma once
/// @file
/// Stage 1 of the paper's two-stage controller on the rover system (docs/two_stage.md): from the
/// load reference to desired rover and joint accelerations of both rover-arms, and the reference
/// states y_r(t) that the same kinematics imply.
///
/// - RoverStage1: per end-effector, the attachment-point reference X_di (load reference composed
///   with the model's grasp frame), the impedance law (eq 18) and the W-weighted IK (eqs 21-23),
///   giving qdd_d in R^20. Sized at construction; compute() does not allocate.
/// - RoverReference: the reference states y_r(t) = (q_r, qdot_r) in R^40 obtained by integrating
///   the velocity-level IK (eq 21, with a closed-loop correction against integration drift) along
///   the attachment-point references from the nominal state. It is the ReferenceTrajectory of
///   the paper's experiments (tracking metrics, NMPC references) and carries the load reference.

#include <array>

#include "octane/core/reference.hpp"
#include "octane/core/types.hpp"
#include "octane/formulations/stage1/impedance.hpp"
#include "octane/experiments/rover/load_reference.hpp"
#include "octane/formulations/stage1/weighted_ik.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {

// The generic stage-1 vocabulary (octane/formulations/stage1) this application is written in.
using formulations::ImpedanceLaw;
using formulations::ImpedanceSettings;
using formulations::Matrix6;
using formulations::Vector6;
using formulations::WeightedIkSettings;
using formulations::WeightedPseudoInverseIk;

/// The grasp frame of arm i (0 = L, 1 = R) of a rover system, in the load frame.
mb::Transform<double> roverGrasp(const RoverSystem& model, int arm);

/// Settings of RoverStage1 (defaults: docs/system.md section 3).
struct RoverStage1Settings {
  ImpedanceSettings
      impedance;          ///< eq 18 per end-effector (M = I, B = 20 I, K = 100 I, feed-forward)
  WeightedIkSettings ik;  ///< eqs 21-23 per rover-arm (W = I over 10 rates, k_N = 5)
  /// Throws octane::Error naming the first bad field.
  void validate() const;
};

/// What stage 1 computed at one sample.
struct RoverStage1Output {
  std::array<RigidMotion, 2> desired;  ///< attachment-point references X_dL, X_dR
  std::array<Vector6, 2> pose_error;   ///< (log(R_d R^T); p_d - p) per end-effector
  std::array<Vector6, 2> commanded;    ///< a_cmd per end-effector (eq 18)
  Eigen::Matrix<double, 20, 1> qdd = Eigen::Matrix<double, 20, 1>::Zero();  ///< desired qdd
  std::array<double, 2> damping{0.0, 0.0};  ///< IK damping lambda per arm (0: undamped)
  /// Smallest singular value of J W^-1/2 per arm (exact when damped, else the threshold: see
  /// WeightedPseudoInverseIk::smallestSingularValue).
  std::array<double, 2> sigma_min{0.0, 0.0};
};

class RoverStage1 {
 public:
  /// Borrows model and reference (they must outlive this object). Throws octane::Error on bad
  /// settings.
  RoverStage1(const RoverSystem& model, const LoadReference& reference,
              RoverStage1Settings settings = {});

  /// Desired accelerations at time t and state y. `d.terms` must hold model.computeTerms(y, d).
  /// Does not allocate.
  void compute(double t, const VectorCRef& y, const RoverSystemData& d, RoverStage1Output& out);

  const RoverStage1Settings& settings() const noexcept { return settings_; }
  const LoadReference& reference() const noexcept { return *reference_; }

 private:
  const RoverSystem* model_;
  const LoadReference* reference_;
  RoverStage1Settings settings_;
  std::array<mb::Transform<double>, 2> grasp_;
  ImpedanceLaw impedance_;
  std::array<WeightedPseudoInverseIk, 2> ik_;
  RigidMotion load_;
};

/// Settings of RoverReference.
struct RoverReferenceSettings {
  LoadReferenceSettings load;  ///< the load's motion (docs/system.md section 3)
  /// IK weight over the 10 rates of a rover-arm (empty: identity), as in RoverStage1Settings.
  Matrix W;
  double step = 1e-3;       ///< s, RK4 step of the reference integration (> 0)
  double clik_gain = 20.0;  ///< 1/s, pose-error feedback of the velocity IK (>= 0)
  /// Throws octane::Error naming the first bad field.
  void validate() const;
};

/// Reference states of the rover system along the load reference (see the file comment). u_ref
/// is zero: every controller here minimises its own effort rather than tracking an input.
class RoverReference final : public ReferenceTrajectory {
 public:
  /// Integrates the reference over [0, load duration] (a few hundred ms at the defaults). Throws
  /// octane::Error on bad settings, or if the IK meets a singularity on the way.
  RoverReference(const RoverSystem& model, RoverReferenceSettings settings = {});

  int nx() const override { return 40; }
  int nu() const override { return 20; }
  /// Cubic Hermite interpolation of the stored samples (q from q and qdot; qdot its derivative);
  /// before 0 and after the end the first and last sample at rest. Does not allocate.
  void evaluate(double t, VectorRef x_ref, VectorRef u_ref) const override;

  const LoadReference& load() const noexcept { return load_; }
  const RoverReferenceSettings& settings() const noexcept { return settings_; }
  /// Largest grasp pose error (inf-norm) met while integrating (how far the stored reference is
  /// from the exact attachment-point references).
  double worstPoseError() const noexcept { return worst_error_; }

 private:
  RoverReferenceSettings settings_;
  LoadReference load_;
  double step_ = 0.0;
  Matrix q_;     ///< 20 x samples
  Matrix qdot_;  ///< 20 x samples
  double worst_error_ = 0.0;
};

}  // namespace octane::experiments
