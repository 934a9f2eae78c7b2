#include "octane/experiments/rover/dms.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

void RoverDmsSettings::validate() const {
  cost.validate("RoverDmsSettings.cost");
  try {
    mpc.validate();
  } catch (const Error& e) {
    throw Error(std::string("RoverDmsSettings.mpc: ") + e.what());
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    std::ostringstream os;
    os << "RoverDmsSettings.tolerance: expected a finite tolerance > 0, got " << tolerance;
    throw Error(os.str());
  }
  if (max_iterations < 1) {
    throw Error("RoverDmsSettings.max_iterations: expected an integer >= 1, got " +
                std::to_string(max_iterations));
  }
  if (!(warm_start_mu > 0.0) || !std::isfinite(warm_start_mu)) {
    std::ostringstream os;
    os << "RoverDmsSettings.warm_start_mu: expected a finite barrier parameter > 0, got "
       << warm_start_mu;
    throw Error(os.str());
  }
}

solvers::CvodeSettings RoverDmsSettings::defaultCvodes() {
  solvers::CvodeSettings cvodes;
  cvodes.rtol = 1e-8;
  cvodes.atol = 1e-10;
  cvodes.method = solvers::CvodeMethod::Adams;
  cvodes.corrector = solvers::CvodeCorrector::FixedPoint;
  // The sensitivities in the error test (out of it the Jacobians are off by 1e-5 and Ipopt fails
  // near convergence), to a tenth of Ipopt's tolerance: docs/dms_rover.md, "Accurate Jacobians".
  cvodes.sensitivity_error_control = true;
  cvodes.sensitivity_tolerances = solvers::SensitivityTolerances::Scalar;
  cvodes.sensitivity_rtol = 1e-7;
  cvodes.sensitivity_atol = 1e-9;
  return cvodes;
}

IntegratorFactory RoverDmsSettings::defaultIntegrator() {
  return solvers::cvodesIntegrator(defaultCvodes());
}

RoverDmsController::RoverDmsController(std::string name, const RoverSystem& model,
                                       RoverDmsSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      settings_((settings.validate(), std::move(settings))),
      ocp_(makeRoverProblem(model, settings_.cost)) {
  auto ipopt = solvers::makeIpoptMpcSolvers(settings_.tolerance, settings_.max_iterations,
                                            settings_.warm_start_mu);
  mpc_ = std::make_unique<formulations::MultipleShootingController>(
      this->name(), *ocp_, std::move(ipopt.cold), settings_.mpc,
      settings_.integrator ? settings_.integrator : RoverDmsSettings::defaultIntegrator(),
      std::move(ipopt.warm));
}

RoverDmsController::~RoverDmsController() = default;

void RoverDmsController::doReset(double t0, const VectorCRef& x0) { mpc_->reset(t0, x0); }

void RoverDmsController::doComputeInput(double t, const VectorCRef& x,
                                        const ReferenceTrajectory& reference, VectorRef u,
                                        ControllerStats& stats) {
  mpc_->computeInput(t, x, reference, u, stats);
}

}  // namespace octane::experiments
