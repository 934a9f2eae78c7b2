#pragma once
/// @file
/// The paper's qLPV-NMPC on the rover system (docs/system.md section 4, eqs 33-35; docs/qlpv_mpc.md).
///
/// Per sample, with y the 40 states, u = (M_L, tau_L, M_R, tau_R) the 20 inputs and Q the 12
/// contact wrenches, the controller solves
/// @code
///   min  sum_{k<N} 1/2 (y_k - y_r,k)^T K (y_k - y_r,k) + 1/2 S_k^T H S_k
///        + 1/2 (y_N - y_r,N)^T (terminal_scale K) (y_N - y_r,N)
///   s.t. y_{k+1} = Ad(rho_k) y_k + Bd(rho_k) u_k + dd(rho_k),   y_0 = measured state
///        Q_k = C(rho_k) y_k + D(rho_k) u_k + z0(rho_k)           (the contact wrenches)
///        |tau_k,j| <= joint limit j,  |wheel torques of M_i,k| <= wheel limit
/// @endcode
/// with S_k = (Q_k, M_k, tau_k), the references y_r,k = y_r(t + k dt) from stage 1
/// (RoverReference) and the exact quasi-LPV realisation of RoverQlpv discretised over dt with
/// rho frozen per stage. The scheduling trajectory rho_k comes from the previous iterate
/// (midpoint (y_k + y_{k+1}) / 2 by default); each sample iterates "build the LTV QP, solve it
/// with RiccatiIpmSolver, update rho from the new prediction" until the prediction changes by less
/// than a tolerance (converged mode) or once (real-time iteration). On a QP failure the input
/// comes from the owned OCA-box allocation controller (status Fallback).

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <string_view>

#include "octane/core/controller.hpp"
#include "octane/formulations/two_stage/rover_allocation.hpp"
#include "octane/formulations/two_stage/rover_stage1.hpp"
#include "octane/models/multibody/rover_qlpv.hpp"
#include "octane/models/multibody/rover_system.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"
#include "octane/solvers/qp/qp_solver.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"

namespace octane::formulations {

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

/// How many scheduling iterations a sample runs.
enum class RoverSchedulingMode {
  Converged,  ///< iterate until the prediction changes by less than tolerance, or max_iterations
  RealTimeIteration,  ///< one QP per sample on the shifted previous prediction ("rti")
};
std::string_view toString(RoverSchedulingMode mode);

/// Where each stage's scheduling state rho_k is taken on the previous iterate.
enum class RoverSchedulingPoint {
  Midpoint,  ///< rho_k = (y_k + y_{k+1}) / 2: second-order accurate fixed point (docs/qlpv.md)
  Start,     ///< rho_k = y_k
};
std::string_view toString(RoverSchedulingPoint point);

/// Settings of RoverQlpvMpcController (docs/qlpv_mpc.md lists the defaults and why).
struct RoverQlpvMpcSettings {
  int horizon = 20;    ///< N, stages with an input (>= 1)
  double dt = 0.01;    ///< s, the sample time of the prediction and of the controller (> 0)
  RoverTrackingWeights tracking;     ///< K
  RoverAllocationWeights effort;     ///< H over S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R)
  /// Terminal weight = terminal_scale * K (>= 0). 100 damps the end of the horizon: with 1 the
  /// last stages' inputs change by 5e-2 rad/s in velocity from one sample to the next and the
  /// scheduling iteration needs 3 QPs per sample instead of 2 (docs/qlpv_mpc.md).
  double terminal_scale = 100.0;
  /// Joint torque limits (input bounds) and the wheel torque limit (8 general rows on the
  /// minimum-norm wheel torques of M_L, M_R); NaN takes the model's RoverSystemParameters values.
  std::array<double, 7> joint_torque_limit{NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  double wheel_torque_limit = NAN;
  RoverSchedulingMode mode = RoverSchedulingMode::Converged;
  /// Converged mode: stop when max_k ||y_k^new - y_k^old||_inf < tolerance (states in m, rad,
  /// m/s, rad/s); > 0.
  double tolerance = 1e-6;
  int max_iterations = 10;  ///< converged mode's cap on QPs per sample (>= 1)
  RoverSchedulingPoint scheduling_point = RoverSchedulingPoint::Midpoint;
  /// The structured QP's settings. Defaults differ from QpSettings': warm start on (shifted
  /// between samples, kept between scheduling iterations) and lifted by only 1e-4, tolerances
  /// 1e-6 (the scheduling tolerance's size; 9 instead of 15 IPM iterations per sample at the same
  /// tracking, docs/qlpv_mpc.md), and the unconstrained check on (QpSettings::try_unconstrained:
  /// away from the actuator limits each QP is one Riccati solve instead of 4-5 IPM iterations).
  solvers::QpSettings qp = [] {
    solvers::QpSettings s;
    s.warm_start = true;
    s.try_unconstrained = true;
    s.warm_start_push = 1e-4;
    s.tol_stationarity = 1e-6;
    s.tol_primal = 1e-6;
    s.tol_complementarity = 1e-6;
    return s;
  }();
  models::multibody::RoverQlpvSettings qlpv;  ///< the hold's series order and scaling
  /// Stage 1 of the OCA-box fallback (and of the first sample's input guess).
  RoverStage1Settings fallback_stage1;

  /// Throws octane::Error naming the first invalid field ("RoverQlpvMpcSettings.horizon: ...").
  void validate() const;
};

/// The qLPV-NMPC controller (see the file comment). Sized at construction; computeInput does not
/// allocate.
///
/// ControllerStats per sample: status Success (converged, or the RTI step), MaxIterations
/// (converged mode hit max_iterations; u_0 of the last QP is applied), or Fallback (a QP did
/// not return Success: the OCA-box input is applied); iterations = scheduling iterations (QPs
/// solved), residual = the final change of the prediction (infinity when the sample's first QP
/// failed); timing.model = reference, qLPV
/// evaluation and discretisation, timing.solver = QP solves (+ the OCA-box on a fallback).
class RoverQlpvMpcController final : public Controller {
 public:
  /// Borrows model and reference (they must outlive the controller). The reference is what the
  /// OCA-box fallback tracks (its load reference); the NMPC tracks the reference passed to
  /// computeInput (in experiments the same RoverReference). Throws octane::Error on bad settings.
  RoverQlpvMpcController(std::string name, const models::multibody::RoverSystem& model,
                         const RoverReference& reference, RoverQlpvMpcSettings settings = {});

  const RoverQlpvMpcSettings& settings() const noexcept { return settings_; }

  // What the last computeInput did.
  int schedulingIterations() const noexcept { return last_iterations_; }
  double finalChange() const noexcept { return last_change_; }
  /// IPM iterations summed over the sample's QPs.
  int qpIterations() const noexcept { return last_qp_iterations_; }
  /// Status of the sample's last QP.
  SolveStatus qpStatus() const noexcept { return last_qp_status_; }
  /// Whether the last sample used the OCA-box fallback.
  bool usedFallback() const noexcept { return last_fallback_; }
  double modelTime() const noexcept { return last_model_time_; }   ///< s
  double solverTime() const noexcept { return last_solver_time_; }  ///< s

  // Counters since the last reset.
  int samples() const noexcept { return samples_; }
  int fallbacks() const noexcept { return fallbacks_; }  ///< samples with a QP failure
  int iterationCapHits() const noexcept { return cap_hits_; }  ///< converged mode, cap reached

  /// The prediction of the sample's last QP: states (40 x N+1, column 0 = the measured state)
  /// and inputs (20 x N). After a fallback, the failed QP's last iterate.
  const Matrix& predictedStates() const noexcept { return result_.x; }
  const Matrix& predictedInputs() const noexcept { return result_.u; }
  /// The scheduling states rho_k (40 x N) the last QP was built at.
  const Matrix& schedulingStates() const noexcept { return rho_; }
  /// The references y_r(t + k dt) of the last sample (40 x N+1).
  const Matrix& references() const noexcept { return y_ref_; }
  /// The last QP (its stage data are the discretisation at schedulingStates()).
  const solvers::LtvQp& qp() const noexcept { return qp_; }
  const solvers::QpResult& qpResult() const noexcept { return result_; }
  const models::multibody::RoverQlpv& qlpv() const noexcept { return qlpv_; }
  const RoverAllocationController& fallback() const noexcept { return fallback_; }
  /// Minimum-norm wheel torques of a rover wrench: torques = wheelTorqueMap() * M_i.
  const Eigen::Matrix<double, 4, 3>& wheelTorqueMap() const noexcept { return torque_map_; }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  void initialGuess(double t, const VectorCRef& x, const ReferenceTrajectory& reference);
  void shiftGuess(const VectorCRef& x);
  void buildStages();

  const models::multibody::RoverSystem* model_;
  RoverQlpvMpcSettings settings_;
  models::multibody::RoverQlpv qlpv_;
  std::unique_ptr<models::multibody::RoverQlpvData> qlpv_data_;
  RoverAllocationController fallback_;
  Eigen::Matrix<double, 4, 3> torque_map_;
  Vector K_;  ///< tracking weight diagonal (40)
  solvers::LtvQp qp_;
  solvers::RiccatiIpmSolver solver_;
  solvers::QpResult result_;
  Matrix Y_;       ///< current scheduling iterate (40 x N+1)
  Matrix rho_;     ///< scheduling states (40 x N)
  Matrix y_ref_;   ///< references (40 x N+1)
  Vector u_ref_;   ///< scratch for ReferenceTrajectory::evaluate (20)
  Vector u_guess_;  ///< the OCA-box input of the initial guess (20)
  bool have_prediction_ = false;

  int last_iterations_ = 0;
  double last_change_ = 0.0;
  int last_qp_iterations_ = 0;
  SolveStatus last_qp_status_ = SolveStatus::Success;
  bool last_fallback_ = false;
  double last_model_time_ = 0.0;
  double last_solver_time_ = 0.0;
  int samples_ = 0;
  int fallbacks_ = 0;
  int cap_hits_ = 0;
};

}  // namespace octane::formulations
