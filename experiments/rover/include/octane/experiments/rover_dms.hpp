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
#include "octane/core/rk4.hpp"
#include "octane/experiments/rover_problem.hpp"
#include "octane/formulations/multiple_shooting.hpp"
#include "octane/models/multibody/rover_system.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

/// How RoverDmsController integrates each shooting interval.
enum class RoverDmsIntegrator { Rk4, Cvodes };

/// Settings of RoverDmsController. The defaults follow docs/dms_rover.md: CVODES with forward
/// sensitivities (rtol 1e-8) and the Gauss-Newton Hessian (the exact cost blocks with the
/// Gauss-Newton contact-wrench block, no curvature of the dynamics): it reaches the same optimum
/// as the finite-difference Hessian in as few iterations at 1/100 of the time; with Ipopt's
/// limited-memory Hessian the N = 10 problem did not converge in 1000 iterations.
struct RoverDmsSettings {
  RoverProblemSettings cost = [] {
    RoverProblemSettings c;
    c.horizon = 10;
    c.terminal_scale = 1.0;
    return c;
  }();
  formulations::MultipleShootingSettings shooting = [] {
    formulations::MultipleShootingSettings s;
    s.finite_difference_hessian = true;
    s.constraint_curvature = false;
    return s;
  }();
  RoverDmsIntegrator integrator = RoverDmsIntegrator::Cvodes;
  Rk4Settings rk4;  ///< with integrator == Rk4
  solvers::CvodeSettings cvodes = [] {
    solvers::CvodeSettings c;
    c.rtol = 1e-8;
    c.atol = 1e-10;
    return c;
  }();
  double tolerance = 1e-6;      ///< Ipopt "tol" and "constr_viol_tol" (> 0)
  int max_iterations = 200;     ///< Ipopt iterations per sample (>= 1)
  double warm_start_mu = 1e-6;  ///< Ipopt "mu_init" of warm samples (> 0)
  bool warm_start = true;       ///< shift and warm-start (otherwise every sample is cold)

  /// Throws octane::Error naming the first invalid field ("RoverDmsSettings.tolerance: ...").
  void validate() const;
  /// The integrator the settings choose.
  IntegratorFactory integratorFactory() const;
};

/// Nonlinear MPC by DMS-Ipopt on the rover system: owns the rover problem and a generic
/// MultipleShootingController on it. ControllerStats are the inner controller's (Ipopt status
/// and iterations; timing split into integration, model, derivatives and solver). Allocates
/// (Ipopt does).
class RoverDmsController final : public Controller {
 public:
  /// Borrows model (it must outlive the controller). Throws octane::Error on bad settings.
  RoverDmsController(std::string name, const models::multibody::RoverSystem& model,
                     RoverDmsSettings settings = {});
  ~RoverDmsController() override;

  const RoverDmsSettings& settings() const noexcept { return settings_; }
  const OptimalControlProblem& problem() const noexcept { return *ocp_; }
  formulations::MultipleShootingController& mpc() noexcept { return *mpc_; }
  /// The last sample's NLP result (prediction in x; see MultipleShootingNlp::states/inputs).
  const NlpResult& lastResult() const noexcept { return mpc_->lastResult(); }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  RoverDmsSettings settings_;
  std::unique_ptr<OptimalControlProblem> ocp_;
  std::unique_ptr<formulations::MultipleShootingController> mpc_;
};

}  // namespace octane::experiments
