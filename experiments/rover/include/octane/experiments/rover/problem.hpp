#pragma once
/// @file
/// The paper's optimal control problem on the rover system (docs/system.md section 4, eq 33;
/// docs/qlpv_mpc.md), built once and fed to both the qLPV-NMPC (through the exact realisation
/// RoverQlpv) and DMS (on the nonlinear model). Per stage k < N, with S_k = (Q_k, M_k, tau_k):
/// @code
///   1/2 (y_k - y_r,k)^T K (y_k - y_r,k)            QuadraticStateCost "tracking"
/// + 1/2 u_k^T R u_k                                QuadraticInputCost "effort" (H's M, tau part)
/// + 1/2 Q(y_k, u_k)^T W Q(y_k, u_k)                RoverContactWrenchCost "contact wrenches"
/// terminal: 1/2 (y_N - y_r,N)^T (terminal_scale K) (y_N - y_r,N)
/// subject to |tau_j| <= joint limit (InputBounds), |min-norm wheel torques of M_i| <= wheel
/// limit (LinearConstraint, 8 rows "wheel torque L1".."wheel torque R4").
/// @endcode
/// Q(y, u) are the contact wrenches of the constrained forward dynamics at the node; the
/// qLPV-NMPC takes them from RoverQlpv's outputs C y + D u + z0 (exact at the scheduling state),
/// DMS from the model.

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {

/// The tracking weight K = diag(...) over y = (q, qdot): one weight per kind of coordinate.
/// Rover pose coordinates are (x, y, psi) of each rover (per m^2 and per rad^2 alike). Against
/// H ~ 1 per N^2 the tracking weights must be large: with the defaults the paper scenario's load
/// error is 1e-6 m RMS; 1e9/1e5 gives 2e-4 m, 1e6/1e3 lets the prediction lag by 0.25 m
/// (docs/qlpv_mpc.md).
struct RoverTrackingWeights {
  double rover_position = 1e10;  ///< x, y, psi of both rovers
  double joint_position = 1e10;  ///< the 14 joint angles
  double rover_velocity = 1e6;   ///< xdot, ydot, psidot of both rovers
  double joint_velocity = 1e6;   ///< the 14 joint rates
  /// Throws octane::Error naming the first negative or non-finite weight.
  void validate() const;
  /// The 40 diagonal entries of K in the order of y.
  Vector diagonal() const;
};

/// 1/2 Q(y, u)^T W Q(y, u) with Q the 12 contact wrenches (Q_L, Q_R) of a RoverSystem, as a
/// ResidualCost with r = Q (so its Hessian is the Gauss-Newton one; luu is exact since Q is
/// affine in u). The residual's Jacobians are RoverSystemData::dQ_dy, dQ_du from the model's
/// calcDiff (about 70 us). Does not allocate.
class RoverContactWrenchCost final : public ResidualCost {
 public:
  /// Borrows model (it must outlive the term). W is 12 x 12, symmetric positive semi-definite
  /// and finite; otherwise octane::Error naming W.
  RoverContactWrenchCost(std::string name, const RoverSystem& model, const MatrixCRef& W);
  bool dependsOnInput() const override { return true; }

 protected:
  std::unique_ptr<CostData> doMakeWorkspace() const override;
  void doResidual(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, ResidualCostData& d) const override;
  void doResidualDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                      const VectorCRef& u_ref, ResidualCostData& d) const override;

 private:
  const RoverSystem* model_;
};

/// The cost, limits and horizon of the rover problem.
struct RoverProblemSettings {
  int horizon = 20;               ///< N (>= 1)
  double dt = 0.01;               ///< s, interval length = control period (> 0)
  RoverTrackingWeights tracking;  ///< K
  RoverAllocationWeights effort;  ///< H over S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R)
  double terminal_scale = 100.0;  ///< terminal weight = terminal_scale * K (>= 0)
  /// Joint torque limits and the wheel torque limit (rover_limits.hpp: > 0, +inf unlimited,
  /// NaN the model's).
  std::array<double, 7> joint_torque_limit{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  double wheel_torque_limit = NAN;

  /// Throws octane::Error naming the first invalid field ("<owner>.horizon: ...").
  void validate(const std::string& owner = "RoverProblemSettings") const;
};

/// The problem of the file comment for model (borrowed: it must outlive the problem). Throws
/// octane::Error on bad settings.
std::unique_ptr<OptimalControlProblem> makeRoverProblem(const RoverSystem& model,
                                                        const RoverProblemSettings& settings);

}  // namespace octane::experiments
