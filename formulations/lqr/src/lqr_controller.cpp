#include "octane/formulations/lqr/lqr_controller.hpp"

#include <limits>
#include <string>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/linear_system.hpp"

namespace octane::formulations {

void LqrSettings::validate() const {
  dare.validate();
  requirePositive("LQR settings: equilibrium_tolerance", equilibrium_tolerance);
}

LqrController::LqrController(const OptimalControlProblem& problem, const VectorCRef& x_op,
                             const VectorCRef& u_op, LqrSettings settings, std::string name)
    : Controller(std::move(name), problem.nx(), problem.nu()),
      x_ref_(Vector::Zero(problem.nx())),
      u_ref_(Vector::Zero(problem.nu())),
      dx_(Vector::Zero(problem.nx())),
      u_lower_(Vector::Constant(problem.nu(), -std::numeric_limits<double>::infinity())),
      u_upper_(Vector::Constant(problem.nu(), std::numeric_limits<double>::infinity())) {
  settings.validate();
  problem.validate();
  if (settings.saturate) {
    for (const auto& term : problem.stageConstraints()) {
      if (term->kind() != ConstraintKind::InputBounds) continue;
      u_lower_ = u_lower_.cwiseMax(term->lower());
      u_upper_ = u_upper_.cwiseMin(term->upper());
    }
    for (Eigen::Index i = 0; i < u_lower_.size(); ++i) {
      if (u_lower_[i] > u_upper_[i]) {
        throw Error("LQR '" + this->name() + "': the problem's input bounds are empty for input '" +
                    problem.dynamics().inputNames()[static_cast<std::size_t>(i)] + "'");
      }
    }
    clip_ = (u_lower_.array() > -std::numeric_limits<double>::infinity()).any() ||
            (u_upper_.array() < std::numeric_limits<double>::infinity()).any();
  }
  const auto& model = problem.dynamics();
  requireSize("LQR '" + this->name() + "': operating point x_op", x_op.size(), problem.nx());
  requireSize("LQR '" + this->name() + "': operating point u_op", u_op.size(), problem.nu());
  requireFinite("LQR '" + this->name() + "': operating point x_op", x_op);
  requireFinite("LQR '" + this->name() + "': operating point u_op", u_op);
  const Vector xr = x_op;
  const Vector ur = u_op;

  auto dyn = model.makeWorkspace();
  model.calcDiff(xr, ur, problem.parameters(), *dyn);
  // A regulator is only meaningful about an equilibrium: with f(x_ref, u_ref) != 0 the
  // linearisation would silently drop a constant drift.
  const double drift = dyn->f.lpNorm<Eigen::Infinity>();
  if (drift > settings.equilibrium_tolerance) {
    throw Error("LQR '" + this->name() +
                "': the operating point (x_op, u_op) is not an "
                "equilibrium of model '" +
                model.name() + "' (max |f| = " + formatNumber(drift) + ", tolerance " +
                formatNumber(settings.equilibrium_tolerance) + ")");
  }
  Ad_.resize(model.nx(), model.nx());
  Bd_.resize(model.nx(), model.nu());
  zeroOrderHold(dyn->fx, dyn->fu, problem.dt(), Ad_, Bd_);

  auto cost = problem.stageCost().makeWorkspace();
  problem.stageCost().calcDiff(xr, ur, xr, ur, *cost);

  if (settings.infinite_horizon) {
    const auto dare = solvers::solveDare(Ad_, Bd_, cost->lxx, cost->luu, cost->lux, settings.dare);
    if (dare.status != SolveStatus::Success) {
      throw Error("LQR '" + this->name() + "': DARE solve failed with status " +
                  std::string(toString(dare.status)) + " after " + std::to_string(dare.iterations) +
                  " iterations (is (A, B) stabilisable, and does the stage cost see every "
                  "mode of A on the unit circle?)");
    }
    K_ = dare.K;
    P_ = dare.P;
  } else {
    Matrix P_N = Matrix::Zero(model.nx(), model.nx());
    if (problem.terminalCost().size() > 0) {
      auto term = problem.terminalCost().makeWorkspace();
      problem.terminalCost().calcDiff(xr, ur, xr, ur, *term);
      P_N = term->lxx;
    }
    auto fh = solvers::solveFiniteHorizonLqr(Ad_, Bd_, cost->lxx, cost->luu, cost->lux, P_N,
                                             problem.horizon());
    K_ = std::move(fh.K.front());
    P_ = std::move(fh.P.front());
  }
}

void LqrController::doReset(double, const VectorCRef&) {}

void LqrController::doComputeInput(double t, const VectorCRef& x,
                                   const ReferenceTrajectory& reference, VectorRef u,
                                   ControllerStats& stats) {
  reference.evaluate(t, x_ref_, u_ref_);
  dx_.noalias() = x - x_ref_;
  u = u_ref_;
  u.noalias() -= K_ * dx_;
  if (clip_) u = u.cwiseMax(u_lower_).cwiseMin(u_upper_);
  stats.status = SolveStatus::Success;
  stats.iterations = 0;
}

}  // namespace octane::formulations
