#pragma once
/// @file
/// Direct multiple shooting on the paper's rover system (docs/system.md section 4, "DMS-Ipopt";
/// docs/dms_rover.md): the rover problem (rover_problem.hpp, the same cost and limits as the
/// qLPV-NMPC) transcribed by the generic formulations::MultipleShootingController on the
/// nonlinear model and solved by Ipopt, each interval integrated by CVODES (default) or RK4.

#include <memory>
#include <string>

#include "octane/core/controller.hpp"
#include "octane/core/integrator.hpp"
#include "octane/core/problem.hpp"
#include "octane/experiments/rover/problem.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

/// Settings of RoverDmsController. The defaults follow docs/dms_rover.md: CVODES with forward
/// sensitivities (rtol 1e-8) and the Gauss-Newton Hessian (the exact cost blocks with the
/// Gauss-Newton contact-wrench block, no curvature of the dynamics): it reaches the same optimum
/// as the finite-difference Hessian in as few iterations at 1/100 of the time; with Ipopt's
/// limited-memory Hessian the N = 10 problem did not converge in 1000 iterations.
struct RoverDmsSettings {
  /// The rover problem: RoverProblemSettings' defaults, which are the qLPV-NMPC's
  /// (RoverQlpvMpcSettings::problem: the same K, H, terminal weight 100 K and limits), at the
  /// paper comparison's horizon N = 10.
  RoverProblemSettings cost = [] {
    RoverProblemSettings c;
    c.horizon = 10;
    return c;
  }();
  formulations::MultipleShootingMpcSettings mpc = [] {
    formulations::MultipleShootingMpcSettings s;
    s.shooting.finite_difference_hessian = true;
    s.shooting.constraint_curvature = false;
    return s;
  }();
  /// The shooting intervals' integrator; empty: defaultIntegrator().
  IntegratorFactory integrator;
  /// Ipopt per sample (octane::solvers::makeIpoptMpcSolvers): tol and constr_viol_tol (> 0),
  /// max_iter (>= 1), mu_init of warm samples (> 0).
  double tolerance = 1e-6;
  int max_iterations = 200;
  /// Below the tolerance, so that a warm sample does not spend its last iterations only on
  /// driving the barrier parameter down (1e-6 cost two of five iterations per sample).
  double warm_start_mu = 1e-9;

  /// CVODES at rtol 1e-8, atol 1e-10 with forward sensitivities: the Adams method with
  /// fixed-point correctors (a 0.01 s interval of this system is not stiff: no Newton matrix and
  /// no linear solve per sensitivity direction), the sensitivities in the error test with scalar
  /// tolerances rtol 1e-7, atol 1e-9, a tenth of Ipopt's tolerance 1e-6 (a tighter `tolerance`
  /// wants tighter sensitivity tolerances too). Out of the error test the steps follow the
  /// states only and the Jacobians Ipopt gets are off by 1e-5 relative, which failed 95 of the
  /// paper scenario's 1000 samples (Restoration_Failed near convergence); at rtol 1e-6 Ipopt
  /// needs twice the iterations in the hold; with the state's tolerances (rtol 1e-8) a sample
  /// takes 1.4x as long for the same iterations (docs/dms_rover.md, "Accurate Jacobians").
  static solvers::CvodeSettings defaultCvodes();
  /// cvodesIntegrator(defaultCvodes()).
  static IntegratorFactory defaultIntegrator();
  /// Throws octane::Error naming the first invalid field ("RoverDmsSettings.tolerance: ...").
  void validate() const;
};

/// Nonlinear MPC by DMS-Ipopt on the rover system: owns the rover problem and a generic
/// MultipleShootingController on it. ControllerStats are the inner controller's (Ipopt status
/// and iterations; timing split into integration, model, derivatives and solver). Allocates
/// (Ipopt does).
class RoverDmsController final : public Controller {
 public:
  /// Borrows model (it must outlive the controller). Throws octane::Error on bad settings.
  RoverDmsController(std::string name, const RoverSystem& model, RoverDmsSettings settings = {});
  ~RoverDmsController() override;

  const RoverDmsSettings& settings() const noexcept { return settings_; }
  const OptimalControlProblem& problem() const noexcept { return *ocp_; }
  formulations::MultipleShootingController& mpc() noexcept { return *mpc_; }
  /// The last sample's NLP result (prediction in x; see MultipleShootingNlp::states/inputs).
  const NlpResult& lastResult() const noexcept { return mpc_->lastResult(); }
  NlpSampleReplay* nlpSampleReplay() noexcept override { return mpc_->nlpSampleReplay(); }

 protected:
  void doSetSolveObserver(SolveObserver* observer) override { mpc_->setSolveObserver(observer); }
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  RoverDmsSettings settings_;
  std::unique_ptr<OptimalControlProblem> ocp_;
  std::unique_ptr<formulations::MultipleShootingController> mpc_;
};

}  // namespace octane::experiments
