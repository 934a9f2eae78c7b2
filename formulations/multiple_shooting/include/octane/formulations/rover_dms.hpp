#pragma once
/// @file
/// Direct multiple shooting on the paper's rover system (docs/system.md section 4, "DMS-Ipopt"; see
/// docs/dms_rover.md): the continuous problem of eq 33 with the same cost and limits as the
/// qLPV-NMPC (RoverQlpvMpcController), transcribed by MultipleShootingNlp and solved by Ipopt.
///
/// The optimal control problem, per stage k < N and with S_k = (Q_k, M_k, tau_k):
/// @code
///   1/2 (y_k - y_r,k)^T K (y_k - y_r,k)            QuadraticStateCost "tracking"
/// + 1/2 u_k^T R u_k                                QuadraticInputCost "effort" (H's M, tau part)
/// + 1/2 Q(y_k, u_k)^T W Q(y_k, u_k)                RoverContactWrenchCost "contact wrenches"
/// terminal: 1/2 (y_N - y_r,N)^T (terminal_scale K) (y_N - y_r,N)
/// subject to |tau_j| <= joint limit (InputBounds), |min-norm wheel torques of M_i| <= wheel
/// limit (LinearConstraint, 8 rows), y' = f(y, u) with u held over each interval of dt.
/// @endcode
/// Q(y, u) are the contact wrenches of the constrained forward dynamics at the node (the same
/// instant at which the qLPV-NMPC's output z_k = C y_k + D u_k is taken), so both controllers
/// minimise the same number over the same horizon; the qLPV scheme does it on its frozen-rho
/// realisation, this one on the nonlinear model.

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "octane/core/controller.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/formulations/multiple_shooting.hpp"
#include "octane/formulations/qlpv_mpc/rover_qlpv_mpc.hpp"
#include "octane/formulations/two_stage/rover_allocation.hpp"
#include "octane/models/multibody/rover_system.hpp"

namespace octane::formulations {

/// 1/2 Q(y, u)^T W Q(y, u) with Q the 12 contact wrenches (Q_L, Q_R) of a RoverSystem.
///
/// Value and gradient are exact (the gradient uses RoverSystemData::dQ_dy and dQ_du from the
/// model's calcDiff). The Hessian is the Gauss-Newton one, lxx = dQ_dy^T W dQ_dy,
/// luu = dQ_du^T W dQ_du, lux = dQ_du^T W dQ_dy: it drops the terms with the second derivatives
/// of Q weighted by W Q. luu is exact (Q is affine in u); lxx and lux are exact where Q = 0.
/// calc costs one forward dynamics, calcDiff one model calcDiff (about 70 us). Does not allocate.
class RoverContactWrenchCost final : public CostTerm {
 public:
  /// Borrows model (it must outlive the term). W is 12 x 12, symmetric positive semi-definite
  /// and finite; otherwise octane::Error naming W.
  RoverContactWrenchCost(std::string name, const models::multibody::RoverSystem& model,
                         const MatrixCRef& W);
  bool dependsOnInput() const override { return true; }
  const Matrix& weight() const noexcept { return W_; }

 protected:
  std::unique_ptr<CostData> doMakeWorkspace() const override;
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, CostData& d) const override;

 private:
  const models::multibody::RoverSystem* model_;
  Matrix W_;
};

/// The cost, limits and horizon shared with the qLPV-NMPC (the same types as
/// RoverQlpvMpcSettings: fromQlpv() copies them).
struct RoverDmsCostSettings {
  int horizon = 10;    ///< N, shooting intervals (>= 1)
  double dt = 0.01;    ///< s, interval length = control period (> 0)
  RoverTrackingWeights tracking;  ///< K
  RoverAllocationWeights effort;  ///< H over S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R)
  double terminal_scale = 1.0;    ///< terminal weight = terminal_scale * K (>= 0)
  /// Joint torque limits and the wheel torque limit; NaN takes the model's values.
  std::array<double, 7> joint_torque_limit{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  double wheel_torque_limit = NAN;

  /// Throws octane::Error naming the first invalid field ("RoverDmsCostSettings.horizon: ...").
  void validate() const;
  /// horizon, dt, tracking, effort, terminal_scale and the limits of a qLPV-NMPC's settings.
  static RoverDmsCostSettings fromQlpv(const RoverQlpvMpcSettings& s);
};

/// The optimal control problem of the file comment for model (borrowed: it must outlive the
/// problem). It holds no references: MultipleShootingNlp::setReferences() gives them per solve
/// (MultipleShootingController sets them from the harness reference each sample). Throws octane::Error on bad settings.
std::unique_ptr<OptimalControlProblem> makeRoverDmsProblem(
    const models::multibody::RoverSystem& model, const RoverDmsCostSettings& settings);

/// Settings of RoverDmsController. The defaults follow docs/dms_rover.md: CVODES with forward
/// sensitivities (rtol 1e-8) and the Gauss-Newton Hessian (the exact cost blocks with the
/// Gauss-Newton contact-wrench block, no curvature of the dynamics): it reaches the same optimum
/// as the finite-difference Hessian in as few iterations at 1/100 of the time; with Ipopt's
/// limited-memory Hessian the N = 10 problem did not converge in 1000 iterations.
struct RoverDmsSettings {
  RoverDmsCostSettings cost;
  MultipleShootingMpcSettings mpc = [] {
    MultipleShootingMpcSettings s;
    s.shooting.finite_difference_hessian = true;
    s.shooting.constraint_curvature = false;
    return s;
  }();
  /// The shooting intervals' integrator; empty: CVODES with rtol 1e-8, atol 1e-10
  /// (defaultIntegrator()).
  IntegratorFactory integrator;
  /// Ipopt per sample (octane::solvers::makeIpoptMpcSolvers): tol, max_iter, warm mu_init.
  double tolerance = 1e-6;
  int max_iterations = 200;
  double warm_start_mu = 1e-6;
  /// CVODES with rtol 1e-8 and atol 1e-10, with forward sensitivities.
  static IntegratorFactory defaultIntegrator();
  /// Throws octane::Error naming the first invalid field.
  void validate() const;
};

/// Nonlinear MPC by DMS-Ipopt on the rover system: owns the problem of makeRoverDmsProblem()
/// and a MultipleShootingController on it (warm-started from the shifted previous solution).
/// ControllerStats are the inner controller's (Ipopt status and iterations; timing split into
/// integration, model, derivatives and solver). Allocates (Ipopt does).
class RoverDmsController final : public Controller {
 public:
  /// Borrows model (it must outlive the controller). Throws octane::Error on bad settings.
  RoverDmsController(std::string name, const models::multibody::RoverSystem& model,
                     RoverDmsSettings settings = {});
  ~RoverDmsController() override;

  const RoverDmsSettings& settings() const noexcept { return settings_; }
  const OptimalControlProblem& problem() const noexcept { return *ocp_; }
  MultipleShootingController& mpc() noexcept { return *mpc_; }
  /// The last sample's NLP result (prediction in x; see MultipleShootingNlp::states/inputs).
  const NlpResult& lastResult() const noexcept { return mpc_->lastResult(); }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  RoverDmsSettings settings_;
  std::unique_ptr<OptimalControlProblem> ocp_;
  std::unique_ptr<MultipleShootingController> mpc_;
};

}  // namespace octane::formulations
