#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"

namespace octane::formulations {

void MultipleShootingMpcSettings::validate() const {
  shooting.validate();
  if (shooting.free_final_time) {
    throw Error(
        "MultipleShootingMpcSettings.shooting.free_final_time: expected false (MPC runs "
        "over a fixed horizon)");
  }
  if (shooting.inputs != InputInterpolation::PiecewiseConstant) {
    throw Error(
        "MultipleShootingMpcSettings.shooting.inputs: expected PiecewiseConstant (the "
        "MPC applies a held input each sample)");
  }
}

MultipleShootingController::MultipleShootingController(std::string name,
                                                       const OptimalControlProblem& ocp,
                                                       std::unique_ptr<NlpSolver> solver,
                                                       const MultipleShootingMpcSettings& settings,
                                                       IntegratorFactory integrator,
                                                       std::unique_ptr<NlpSolver> warm_solver)
    : Controller(std::move(name), ocp.nx(), ocp.nu()),
      ocp_(&ocp),
      settings_(settings),
      cold_(std::move(solver)),
      warm_(std::move(warm_solver)),
      integrator_(integrator) {
  if (!cold_) {
    throw Error("MultipleShootingController '" + this->name() +
                "': solver is null (expected an NlpSolver, e.g. IpoptSolver or NloptSolver)");
  }
  settings_.validate();
  if (ocp.hasFreeFinalTime()) {
    throw Error("MultipleShootingController '" + this->name() +
                "': the problem has a free final time (MPC runs over a fixed horizon)");
  }
  nlp_ = std::make_unique<MultipleShootingNlp>(ocp, settings_.shooting, std::move(integrator));
  x_ref_ = Matrix::Zero(ocp.nx(), ocp.horizon() + 1);
  u_ref_ = Matrix::Zero(ocp.nu(), ocp.horizon());
  u_unused_ = Vector::Zero(ocp.nu());
}

MultipleShootingController::~MultipleShootingController() = default;

void MultipleShootingController::doReset(double, const VectorCRef& x0) {
  have_previous_ = false;
  sample_ = 0;
  nlp_->setInitialState(x0);
}

void MultipleShootingController::doSetSolveObserver(SolveObserver* observer) {
  observer_ = observer;
  nlp_observer_ = dynamic_cast<NlpObserver*>(observer);
  if (nlp_observer_ != nullptr) {
    const Eigen::Index n = nlp_->n(), m = nlp_->m();
    guess0_ = Vector::Zero(n);
    lambda0_ = Vector::Zero(m);
    z_lower0_ = Vector::Zero(n);
    z_upper0_ = Vector::Zero(n);
  }
}

void MultipleShootingController::resolveSample(const NlpSampleInput& in, NlpSolver* solver,
                                               NlpResult& result) {
  const int N = ocp_->horizon();
  const std::string what = "controller '" + name() + "': recorded sample ";
  requireSize(what + "state", in.state.size(), nx());
  requireShape(what + "x_ref", in.x_ref, nx(), N + 1);
  requireShape(what + "u_ref", in.u_ref, nu(), N);
  requireFinite(what + "state", in.state);
  requireFinite(what + "x_ref", in.x_ref);
  requireFinite(what + "u_ref", in.u_ref);
  if (!replay_nlp_) {
    replay_nlp_ = std::make_unique<MultipleShootingNlp>(*ocp_, settings_.shooting, integrator_);
  }
  MultipleShootingNlp& nlp = *replay_nlp_;
  const Eigen::Index n = nlp.n(), m = nlp.m();
  requireSize(what + "initial_guess", in.initial_guess.size(), n);
  requireSize(what + "lambda0", in.lambda0.size(), m);
  requireSize(what + "z_lower0", in.z_lower0.size(), n);
  requireSize(what + "z_upper0", in.z_upper0.size(), n);
  requireFinite(what + "lambda0", in.lambda0);
  requireFinite(what + "z_lower0", in.z_lower0);
  requireFinite(what + "z_upper0", in.z_upper0);
  nlp.setReferences(in.x_ref, in.u_ref);
  nlp.setInitialState(in.state);
  nlp.setInitialGuess(in.initial_guess);
  result.lambda = in.lambda0;
  result.z_lower = in.z_lower0;
  result.z_upper = in.z_upper0;
  result.x = in.initial_guess;
  result.g = Vector::Zero(m);  // sized: NlpSolver::solve keeps the multipliers of a sized result
  result.has_multipliers = in.warm;
  NlpSolver& s = solver != nullptr ? *solver : (in.warm && warm_ ? *warm_ : *cold_);
  s.solve(nlp, result);
}

const NlpProblem& MultipleShootingController::sampleProblem() const {
  if (!replay_nlp_) {
    throw Error("controller '" + name() + "': sampleProblem() before resolveSample()");
  }
  return *replay_nlp_;
}

void MultipleShootingController::doComputeInput(double t, const VectorCRef& x,
                                                const ReferenceTrajectory& reference, VectorRef u,
                                                ControllerStats& stats) {
  if (reference.nx() != nx() || reference.nu() != nu()) {
    throw Error("controller '" + name() + "': reference of size (" +
                std::to_string(reference.nx()) + ", " + std::to_string(reference.nu()) +
                "), expected (" + std::to_string(nx()) + ", " + std::to_string(nu()) + ")");
  }
  const double dt = ocp_->dt();
  const int N = ocp_->horizon();
  for (int k = 0; k <= N; ++k) {
    reference.evaluate(t + k * dt, x_ref_.col(k),
                       k < N ? VectorRef(u_ref_.col(k)) : VectorRef(u_unused_));
  }
  nlp_->setReferences(x_ref_, u_ref_);

  const bool warm = settings_.warm_start && have_previous_;
  if (warm) {
    nlp_->shift(result_);
  } else {
    // Cold start: every node at the measured state, inputs at their reference.
    Matrix X = x.replicate(1, N + 1);
    nlp_->setInitialTrajectory(X, u_ref_);
  }
  nlp_->setInitialState(x);
  NlpSolver& solver = warm && warm_ ? *warm_ : *cold_;
  const int sample = sample_++;
  if (nlp_observer_ != nullptr) {
    // The start of the solve, as the record reports it (the solver overwrites result_).
    guess0_ = nlp_->initialGuess();
    if (warm && result_.lambda.size() == lambda0_.size()) {
      lambda0_ = result_.lambda;
      z_lower0_ = result_.z_lower;
      z_upper0_ = result_.z_upper;
    } else {
      lambda0_.setZero();
      z_lower0_.setZero();
      z_upper0_.setZero();
    }
  }
  solver.solve(*nlp_, result_);
  have_previous_ =
      result_.status == SolveStatus::Success || result_.status == SolveStatus::MaxIterations;
  u = result_.x.segment(nlp_->inputIndex(0), nu());
  stats.status = result_.status;
  stats.iterations = result_.iterations;
  stats.residual = result_.constraint_violation;
  stats.timing.integrator = result_.timing.integration;
  stats.timing.model = std::max(
      0.0, result_.timing.function_evaluations - result_.evaluations.value_integration_time);
  stats.timing.derivatives =
      std::max(0.0, result_.timing.derivatives - result_.evaluations.sensitivity_integration_time);
  stats.timing.solver = result_.timing.solver;
  if (result_.status != SolveStatus::Success) {
    // Failure path only: the solver's status and the constraint the final iterate violates most,
    // by name ("continuity 3->4 [pole angle]", "cart force limit at node 2").
    std::string detail = result_.solver_status;
    if (!result_.worst_violation.empty()) detail += "; worst " + result_.worst_violation;
    stats.setDetail(detail);
  }
  if (nlp_observer_ != nullptr &&
      (result_.status != SolveStatus::Success || observer_->wantsSample(sample))) {
    const NlpSolveRecord record{name(),   sample,        t,         x,      x_ref_,
                                u_ref_,   solver.name(), warm,      *nlp_,  guess0_,
                                lambda0_, z_lower0_,     z_upper0_, result_};
    nlp_observer_->onNlpSolve(record);
  }
}

}  // namespace octane::formulations
