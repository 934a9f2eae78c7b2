#pragma once
/// @file
/// The paper's qLPV-NMPC on the rover system (docs/system.md section 4, eqs 33-35;
/// docs/qlpv_mpc.md): the generic formulations::QlpvMpcController on the rover problem
/// (rover_problem.hpp) with the exact quasi-LPV realisation RoverQlpv, midpoint scheduling and the
/// OCA-box allocation as its fallback (and first-sample guess).
///
/// Per sample, with y the 40 states, u = (M_L, tau_L, M_R, tau_R) the 20 inputs and Q the 12
/// contact wrenches, the QP is
/// @code
///   min  sum_{k<N} 1/2 (y_k - y_r,k)^T K (y_k - y_r,k) + 1/2 S_k^T H S_k
///        + 1/2 (y_N - y_r,N)^T (terminal_scale K) (y_N - y_r,N)
///   s.t. y_{k+1} = Ad(rho_k) y_k + Bd(rho_k) u_k + dd(rho_k),   y_0 = measured state
///        Q_k = C(rho_k) y_k + D(rho_k) u_k + z0(rho_k)           (the contact wrenches)
///        |tau_k,j| <= joint limit j,  |wheel torques of M_i,k| <= wheel limit
/// @endcode
/// with S_k = (Q_k, M_k, tau_k) and the references y_r,k = y_r(t + k dt) from stage 1
/// (RoverReference).

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "octane/core/controller.hpp"
#include "octane/core/problem.hpp"
#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/problem.hpp"
#include "octane/experiments/rover/stage1.hpp"
#include "octane/formulations/qlpv_mpc/qlpv_mpc.hpp"
#include "octane/experiments/rover/qlpv.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {

using RoverSchedulingMode = formulations::SchedulingMode;
using RoverSchedulingPoint = formulations::SchedulingPoint;

/// The rover's defaults of the generic controller's settings: midpoint scheduling (the paper's
/// eq 35 frozen at the interval's midpoint) and the first QP built along the rollout, since the
/// exact realisation's rollout is a trajectory of the model (docs/qlpv_mpc.md, "The scheduling
/// iteration"). Everything else is formulations::QlpvMpcSettings' default.
formulations::QlpvMpcSettings roverQlpvMpcDefaults();

/// Settings of RoverQlpvMpcController (docs/qlpv_mpc.md lists the defaults and why), composed of
/// the settings of the parts it builds: the rover problem (shared with DMS), the generic
/// controller, the realisation and the fallback's stage 1.
struct RoverQlpvMpcSettings {
  /// Horizon, dt, the weights K and H, the terminal scale and the limits (rover_problem.hpp;
  /// NaN limits: the model's, rover_limits.hpp). The OCA-box fallback takes the same H and limits.
  RoverProblemSettings problem;
  /// Mode, tolerance, iterations, scheduling point, threads, the structured QP's settings and
  /// its backend (empty qp_solver: the Riccati interior point).
  formulations::QlpvMpcSettings mpc = roverQlpvMpcDefaults();
  RoverQlpvSettings qlpv;  ///< the hold's series order and scaling
  /// Stage 1 of the OCA-box fallback (and of the first sample's input guess).
  RoverStage1Settings fallback_stage1;

  /// Throws octane::Error naming the first invalid field ("RoverQlpvMpcSettings.problem.horizon:
  /// ...").
  void validate() const;
};

/// The rover's qLPV-NMPC: owns the rover problem, the realisation and the generic controller
/// (which owns the OCA-box fallback) and forwards to it. Sized at construction; computeInput
/// does not allocate. ControllerStats as formulations::QlpvMpcController's.
class RoverQlpvMpcController final : public Controller {
 public:
  /// Borrows model and reference (they must outlive the controller). The reference is what the
  /// OCA-box fallback tracks (its load reference); the NMPC tracks the reference passed to
  /// computeInput (in experiments the same RoverReference). Throws octane::Error on bad settings.
  RoverQlpvMpcController(std::string name, const RoverSystem& model,
                         const RoverReference& reference, RoverQlpvMpcSettings settings = {});
  ~RoverQlpvMpcController() override;

  /// The settings with the limits resolved to numbers.
  const RoverQlpvMpcSettings& settings() const noexcept { return settings_; }
  const OptimalControlProblem& problem() const noexcept { return *problem_; }
  const formulations::QlpvMpcController& mpc() const noexcept { return *mpc_; }

  int schedulingIterations() const noexcept { return mpc_->schedulingIterations(); }
  double finalChange() const noexcept { return mpc_->finalChange(); }
  int qpIterations() const noexcept { return mpc_->qpIterations(); }
  SolveStatus qpStatus() const noexcept { return mpc_->qpStatus(); }
  bool usedFallback() const noexcept { return mpc_->usedFallback(); }
  double modelTime() const noexcept { return mpc_->modelTime(); }
  double solverTime() const noexcept { return mpc_->solverTime(); }
  int samples() const noexcept { return mpc_->samples(); }
  int fallbacks() const noexcept { return mpc_->fallbacks(); }
  int iterationCapHits() const noexcept { return mpc_->iterationCapHits(); }
  /// States (40 x N+1) and inputs (20 x N) of the sample's last QP.
  const Matrix& predictedStates() const noexcept { return mpc_->predictedStates(); }
  const Matrix& predictedInputs() const noexcept { return mpc_->predictedInputs(); }
  /// The scheduling states rho_k (40 x N) the last QP was built at.
  const Matrix& schedulingStates() const noexcept { return mpc_->schedulingVariables(); }
  const Matrix& references() const noexcept { return mpc_->references(); }
  const solvers::LtvQp& qp() const noexcept { return mpc_->qp(); }
  const solvers::QpResult& qpResult() const noexcept { return mpc_->qpResult(); }
  const RoverQlpv& qlpv() const noexcept { return qlpv_; }
  const RoverAllocationController& fallback() const noexcept { return *fallback_; }
  /// Minimum-norm wheel torques of a rover wrench: torques = wheelTorqueMap() * M_i.
  const Eigen::Matrix<double, 4, 3>& wheelTorqueMap() const noexcept { return torque_map_; }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;
  void doSetSolveObserver(SolveObserver* observer) override { mpc_->setSolveObserver(observer); }

 private:
  RoverQlpvMpcSettings settings_;
  std::unique_ptr<OptimalControlProblem> problem_;
  RoverQlpv qlpv_;
  const RoverAllocationController* fallback_;  // owned by mpc_
  std::unique_ptr<formulations::QlpvMpcController> mpc_;
  Eigen::Matrix<double, 4, 3> torque_map_;
};

}  // namespace octane::experiments
