#include "octane/experiments/rover_dms.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"

namespace octane::experiments {

using models::multibody::RoverSystem;

void RoverDmsSettings::validate() const {
  cost.validate("RoverDmsSettings.cost");
  auto nested = [](const std::string& field, auto&& check) {
    try {
      check();
    } catch (const Error& e) {
      throw Error("RoverDmsSettings." + field + ": " + e.what());
    }
  };
  nested("shooting", [&] { shooting.validate(); });
  if (shooting.free_final_time) {
    throw Error("RoverDmsSettings.shooting.free_final_time: expected false (MPC runs over a fixed "
                "horizon)");
  }
  if (integrator == RoverDmsIntegrator::Rk4) {
    nested("rk4", [&] { rk4.validate(); });
  } else {
    nested("cvodes", [&] { cvodes.validate(); });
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

IntegratorFactory RoverDmsSettings::integratorFactory() const {
  return integrator == RoverDmsIntegrator::Rk4 ? rk4Integrator(rk4)
                                               : solvers::cvodesIntegrator(cvodes);
}

RoverDmsController::RoverDmsController(std::string name, const RoverSystem& model,
                                       RoverDmsSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      settings_((settings.validate(), std::move(settings))),
      ocp_(makeRoverProblem(model, settings_.cost)) {
  solvers::IpoptSettings cold;
  cold.tolerance = settings_.tolerance;
  cold.constraint_tolerance = settings_.tolerance;
  cold.max_iterations = settings_.max_iterations;
  solvers::IpoptSettings warm = cold;
  warm.warm_start = true;
  warm.mu_init = settings_.warm_start_mu;
  formulations::MultipleShootingMpcSettings mpc;
  mpc.shooting = settings_.shooting;
  mpc.warm_start = settings_.warm_start;
  mpc_ = std::make_unique<formulations::MultipleShootingController>(
      this->name(), *ocp_, std::make_unique<solvers::IpoptSolver>(cold), mpc,
      settings_.integratorFactory(), std::make_unique<solvers::IpoptSolver>(warm));
}

RoverDmsController::~RoverDmsController() = default;

void RoverDmsController::doReset(double t0, const VectorCRef& x0) { mpc_->reset(t0, x0); }

void RoverDmsController::doComputeInput(double t, const VectorCRef& x,
                                        const ReferenceTrajectory& reference, VectorRef u,
                                        ControllerStats& stats) {
  mpc_->computeInput(t, x, reference, u, stats);
}

}  // namespace octane::experiments
