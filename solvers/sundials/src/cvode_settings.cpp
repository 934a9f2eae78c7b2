// CvodeSettings::validate() and IntegratorStats::accumulate(): the same with or without SUNDIALS
// (cvode_integrator.cpp, or cvode_unavailable.cpp in a build without it).
#include <cmath>
#include <sstream>
#include <string>

#include "octane/core/error.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::solvers {

void IntegratorStats::accumulate(const IntegratorStats& other) {
  calls += other.calls;
  steps += other.steps;
  rhs_evaluations += other.rhs_evaluations;
  jacobian_evaluations += other.jacobian_evaluations;
  sensitivity_rhs_evaluations += other.sensitivity_rhs_evaluations;
  sensitivity_nonlinear_iterations += other.sensitivity_nonlinear_iterations;
  linear_solver_setups += other.linear_solver_setups;
  error_test_failures += other.error_test_failures;
  nonlinear_iterations += other.nonlinear_iterations;
  nonlinear_convergence_failures += other.nonlinear_convergence_failures;
  last_step_size = other.last_step_size;
  last_order = other.last_order;
}

void CvodeSettings::validate() const {
  auto fail = [](const char* field, const std::string& expected, double got) {
    std::ostringstream os;
    os << "CvodeSettings." << field << ": expected " << expected << ", got " << got;
    throw Error(os.str());
  };
  if (method != CvodeMethod::Bdf && method != CvodeMethod::Adams) {
    fail("method", "Bdf or Adams", static_cast<double>(method));
  }
  if (corrector != CvodeCorrector::Newton && corrector != CvodeCorrector::FixedPoint) {
    fail("corrector", "Newton or FixedPoint", static_cast<double>(corrector));
  }
  if (linear_solver != CvodeLinearSolver::EigenLu &&
      linear_solver != CvodeLinearSolver::SundialsDense) {
    fail("linear_solver", "EigenLu or SundialsDense", static_cast<double>(linear_solver));
  }
  if (!(rtol > 0.0) || !std::isfinite(rtol)) fail("rtol", "a positive finite number", rtol);
  if (!(atol > 0.0) || !std::isfinite(atol)) fail("atol", "a positive finite number", atol);
  if (max_steps < 1) fail("max_steps", "at least 1", static_cast<double>(max_steps));
  if (!(max_step_size >= 0.0) || !std::isfinite(max_step_size)) {
    fail("max_step_size", "0 (no limit) or a positive finite number", max_step_size);
  }
  const int order_limit = method == CvodeMethod::Bdf ? 5 : 12;
  if (max_order < 0 || max_order > order_limit) {
    fail("max_order",
         "0 (the method's maximum) or 1.." + std::to_string(order_limit) + " for this method",
         max_order);
  }
  if (max_nonfinite_retries < 0) {
    fail("max_nonfinite_retries", "0 or more", max_nonfinite_retries);
  }
  if (sensitivity_method != SensitivityMethod::Staggered &&
      sensitivity_method != SensitivityMethod::Simultaneous) {
    fail("sensitivity_method", "Staggered or Simultaneous",
         static_cast<double>(sensitivity_method));
  }
  if (sensitivity_tolerances != SensitivityTolerances::Estimated &&
      sensitivity_tolerances != SensitivityTolerances::Scalar) {
    fail("sensitivity_tolerances", "Estimated or Scalar",
         static_cast<double>(sensitivity_tolerances));
  }
  if (!(sensitivity_rtol > 0.0) || !std::isfinite(sensitivity_rtol)) {
    fail("sensitivity_rtol", "a positive finite number", sensitivity_rtol);
  }
  if (!(sensitivity_atol > 0.0) || !std::isfinite(sensitivity_atol)) {
    fail("sensitivity_atol", "a positive finite number", sensitivity_atol);
  }
  if (linear_solver_setup_frequency < 0) {
    fail("linear_solver_setup_frequency", "0 (CVODE's default) or more",
         static_cast<double>(linear_solver_setup_frequency));
  }
  if (jacobian_evaluation_frequency < 0) {
    fail("jacobian_evaluation_frequency", "0 (CVODE's default) or more",
         static_cast<double>(jacobian_evaluation_frequency));
  }
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step)) {
    fail("initial_step", "0 (CVODE's estimate) or a positive finite step", initial_step);
  }
}

}  // namespace octane::solvers
