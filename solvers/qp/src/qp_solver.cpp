#include "octane/solvers/qp/qp_solver.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "octane/core/error.hpp"

namespace octane::solvers {
namespace {

std::string number(double v) {  // %g: 1e-12 reads as 1e-12, not 0.000000
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void QpSettings::validate() const {
  auto positive = [](const char* field, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw Error(std::string("QpSettings ") + field + ": expected a finite value > 0, got " +
                  number(value));
    }
  };
  if (max_iterations < 1) {
    throw Error("QpSettings max_iterations: expected >= 1, got " + std::to_string(max_iterations));
  }
  positive("tol_stationarity", tol_stationarity);
  positive("tol_primal", tol_primal);
  positive("tol_complementarity", tol_complementarity);
  positive("tol_infeasibility", tol_infeasibility);
  positive("warm_start_push", warm_start_push);
  positive("initial_slack", initial_slack);
  if (!(step_fraction > 0.0 && step_fraction < 1.0)) {
    throw Error("QpSettings step_fraction: expected a value in (0, 1), got " +
                number(step_fraction));
  }
  positive("kkt_regularization", kkt_regularization);
  if (refinement_steps < 0) {
    throw Error("QpSettings refinement_steps: expected >= 0, got " +
                std::to_string(refinement_steps));
  }
}

LtvQpSolver::LtvQpSolver(const LtvQpDimensions& dims, const QpSettings& settings)
    : dims_(dims), settings_(settings) {
  dims_.validate();
  settings_.validate();
}

void LtvQpSolver::setSettings(const QpSettings& settings) {
  settings.validate();
  settings_ = settings;
}

void LtvQpSolver::solve(const LtvQp& qp, QpResult& result) {
  if (!(qp.dims() == dims_)) {
    throw Error(std::string("LtvQpSolver '") + std::string(name()) +
                "': the QP's dimensions differ from those the solver was built for");
  }
  qp.validate();
  doSolve(qp, result);
}

}  // namespace octane::solvers
