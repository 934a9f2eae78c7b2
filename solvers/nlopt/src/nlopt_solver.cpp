#include "octane/solvers/nlopt/nlopt_solver.hpp"

#include <nlopt.h>

#include <Eigen/QR>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>
#include <vector>

#include "nlopt_algorithms.hpp"
#include "octane/core/error.hpp"

namespace octane::solvers {
namespace {

const char* resultName(nlopt_result r) {
  switch (r) {
    case NLOPT_FAILURE:
      return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS:
      return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP:
      return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS:
      return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED:
      return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED:
      return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED";
    default:
      return "unknown NLopt result";
  }
}

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

/// One NLopt constraint row: sign * (g[row] - bound) (<= 0 or == 0).
struct Row {
  int row;
  double sign;
  double bound;
};

/// What NLopt's C callbacks see. Constraint values and Jacobian are cached per point, because
/// NLopt asks for the equality and the inequality block separately at the same x.
struct Context {
  NlpProblem* problem = nullptr;
  nlopt_opt opt = nullptr;
  std::vector<Row> eq;
  std::vector<Row> ineq;
  Vector x;
  Vector g;
  Vector jac_values;
  Matrix jac;  // dense m x n
  bool g_valid = false;
  bool jac_valid = false;
  std::exception_ptr error;

  void update(const double* xp, bool need_jacobian) {
    const Eigen::Map<const Vector> xm(xp, x.size());
    if (xm != x) {
      x = xm;
      g_valid = false;
      jac_valid = false;
    }
    if (!g_valid) {
      problem->constraints(x, g);
      g_valid = true;
    }
    if (need_jacobian && !jac_valid) {
      problem->jacobianValues(x, jac_values);
      const SparsityPattern& p = problem->jacobianPattern();
      jac.setZero();
      for (int k = 0; k < p.nnz(); ++k) jac(p.rows[k], p.cols[k]) = jac_values[k];
      jac_valid = true;
    }
  }

  void fail() {
    if (!error) error = std::current_exception();
    nlopt_force_stop(opt);
  }
};

double objectiveCallback(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Context*>(data);
  try {
    const Eigen::Map<const Vector> xm(x, n);
    const double f = c->problem->objective(xm);
    if (grad != nullptr) c->problem->gradient(xm, Eigen::Map<Vector>(grad, n));
    return f;
  } catch (...) {
    c->fail();
    return 0.0;
  }
}

void fillRows(const std::vector<Row>& rows, Context& c, double* result, unsigned n, const double* x,
              double* grad) {
  try {
    c.update(x, grad != nullptr);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      result[i] = r.sign * (c.g[r.row] - r.bound);
      if (grad != nullptr) {
        // NLopt wants d result_i / d x_j at grad[i * n + j] (row-major).
        Eigen::Map<Vector>(grad + i * n, n) = r.sign * c.jac.row(r.row).transpose();
      }
    }
  } catch (...) {
    c.fail();
  }
}

void equalityCallback(unsigned, double* result, unsigned n, const double* x, double* grad,
                      void* data) {
  auto* c = static_cast<Context*>(data);
  fillRows(c->eq, *c, result, n, x, grad);
}

void inequalityCallback(unsigned, double* result, unsigned n, const double* x, double* grad,
                        void* data) {
  auto* c = static_cast<Context*>(data);
  fillRows(c->ineq, *c, result, n, x, grad);
}

void check(nlopt_result r, const char* what) {
  if (r < 0) throw Error(std::string("NloptSolver: ") + what + " failed (" + resultName(r) + ")");
}

/// Least-squares multipliers on the active set: grad f + J_A^T lambda_A - z_L + z_U = 0.
void estimateMultipliers(NlpProblem& problem, const NloptSettings& s, NlpResult& result) {
  const int n = problem.n();
  const int m = problem.m();
  Vector grad(n);
  problem.gradient(result.x, grad);
  Vector jac_values(problem.jacobianPattern().nnz());
  problem.jacobianValues(result.x, jac_values);
  Matrix J = Matrix::Zero(m, n);
  const SparsityPattern& p = problem.jacobianPattern();
  for (int k = 0; k < p.nnz(); ++k) J(p.rows[k], p.cols[k]) = jac_values[k];

  auto active = [&](double value, double bound) {
    return std::isfinite(bound) &&
           std::abs(value - bound) <= s.active_tolerance * std::max(1.0, std::abs(bound));
  };
  // Columns of A: one per active row (J_i^T), active lower bound (-e_j), active upper bound (e_j).
  std::vector<int> rows;
  std::vector<int> lower;
  std::vector<int> upper;
  for (int i = 0; i < m; ++i) {
    if (active(result.g[i], problem.constraintLower()[i]) ||
        active(result.g[i], problem.constraintUpper()[i])) {
      rows.push_back(i);
    }
  }
  for (int j = 0; j < n; ++j) {
    if (active(result.x[j], problem.variableLower()[j]))
      lower.push_back(j);
    else if (active(result.x[j], problem.variableUpper()[j]))
      upper.push_back(j);
  }
  const int na = static_cast<int>(rows.size() + lower.size() + upper.size());
  result.lambda.setZero();
  result.z_lower.setZero();
  result.z_upper.setZero();
  if (na > 0) {
    Matrix A = Matrix::Zero(n, na);
    int col = 0;
    for (int i : rows) A.col(col++) = J.row(i).transpose();
    for (int j : lower) A(j, col++) = -1.0;
    for (int j : upper) A(j, col++) = 1.0;
    const Vector mu = A.completeOrthogonalDecomposition().solve(-grad);
    col = 0;
    for (int i : rows) result.lambda[i] = mu[col++];
    for (int j : lower) result.z_lower[j] = std::max(0.0, mu[col++]);
    for (int j : upper) result.z_upper[j] = std::max(0.0, mu[col++]);
  }
  result.has_multipliers = true;
}

}  // namespace

std::vector<std::string> nloptAlgorithmNames() {
  std::vector<std::string> names;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    names.emplace_back(nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a)));
  }
  return names;
}

namespace {

nlopt_algorithm resolveAlgorithm(const NloptSettings& s) {
  if (s.algorithm_name.empty()) {
    return s.algorithm == NloptAlgorithm::Slsqp ? NLOPT_LD_SLSQP : NLOPT_LN_COBYLA;
  }
  const int a = static_cast<int>(nlopt_algorithm_from_string(s.algorithm_name.c_str()));
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS) {
    std::string list;
    for (const auto& n : nloptAlgorithmNames()) list += (list.empty() ? "" : ", ") + n;
    throw Error("NloptSettings.algorithm_name: NLopt has no algorithm '" + s.algorithm_name +
                "' (expected one of: " + list + ")");
  }
  return static_cast<nlopt_algorithm>(a);
}

/// Gradient-based algorithms ("LD_...", "GD_...") have derivatives for a multiplier estimate.
bool usesGradients(nlopt_algorithm a) {
  const std::string name = nlopt_algorithm_to_string(a);
  return name.size() > 1 && name[1] == 'D';
}

}  // namespace

namespace nlopt_detail {

void checkAlgorithmName(const NloptSettings& settings) { (void)resolveAlgorithm(settings); }

}  // namespace nlopt_detail

bool nloptAvailable() noexcept { return true; }

NloptSolver::NloptSolver(const NloptSettings& settings) : NlpSolver("nlopt"), settings_(settings) {
  settings_.validate();
}

void NloptSolver::doSolve(NlpProblem& problem, NlpResult& result) {
  const int n = problem.n();
  const int m = problem.m();
  const nlopt_algorithm algorithm = resolveAlgorithm(settings_);
  OptPtr opt(nlopt_create(algorithm, static_cast<unsigned>(n)));
  if (!opt) throw Error("NloptSolver: nlopt_create failed");

  Context c;
  c.problem = &problem;
  c.opt = opt.get();
  c.x = Vector::Constant(n, std::nan(""));  // no point cached yet
  c.g = Vector::Zero(m);
  c.jac_values = Vector::Zero(problem.jacobianPattern().nnz());
  c.jac = Matrix::Zero(m, n);
  for (int i = 0; i < m; ++i) {
    const double lo = problem.constraintLower()[i];
    const double hi = problem.constraintUpper()[i];
    if (lo == hi) {
      c.eq.push_back({i, 1.0, lo});
    } else {
      if (std::isfinite(lo)) c.ineq.push_back({i, -1.0, lo});
      if (std::isfinite(hi)) c.ineq.push_back({i, 1.0, hi});
    }
  }

  check(nlopt_set_lower_bounds(opt.get(), problem.variableLower().data()), "setting lower bounds");
  check(nlopt_set_upper_bounds(opt.get(), problem.variableUpper().data()), "setting upper bounds");
  check(nlopt_set_min_objective(opt.get(), objectiveCallback, &c), "setting the objective");
  if (!c.eq.empty()) {
    const std::vector<double> tol(c.eq.size(), settings_.constraint_tolerance);
    check(nlopt_add_equality_mconstraint(opt.get(), static_cast<unsigned>(c.eq.size()),
                                         equalityCallback, &c, tol.data()),
          "adding the equality constraints");
  }
  if (!c.ineq.empty()) {
    const std::vector<double> tol(c.ineq.size(), settings_.constraint_tolerance);
    check(nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(c.ineq.size()),
                                           inequalityCallback, &c, tol.data()),
          "adding the inequality constraints");
  }
  check(nlopt_set_xtol_rel(opt.get(), settings_.relative_x_tolerance), "setting xtol_rel");
  check(nlopt_set_ftol_rel(opt.get(), settings_.relative_f_tolerance), "setting ftol_rel");
  check(nlopt_set_maxeval(opt.get(), settings_.max_evaluations), "setting maxeval");
  if (settings_.absolute_x_tolerance > 0.0) {
    check(nlopt_set_xtol_abs1(opt.get(), settings_.absolute_x_tolerance), "setting xtol_abs");
  }
  if (settings_.absolute_f_tolerance > 0.0) {
    check(nlopt_set_ftol_abs(opt.get(), settings_.absolute_f_tolerance), "setting ftol_abs");
  }
  if (std::isfinite(settings_.stop_value)) {
    check(nlopt_set_stopval(opt.get(), settings_.stop_value), "setting stopval");
  }
  if (settings_.max_time > 0.0)
    check(nlopt_set_maxtime(opt.get(), settings_.max_time), "setting maxtime");
  if (settings_.initial_step > 0.0) {
    check(nlopt_set_initial_step1(opt.get(), settings_.initial_step), "setting the initial step");
  }

  // NLopt rejects a start outside the bounds; the projection is the natural start inside them.
  Vector x =
      problem.initialGuess().cwiseMax(problem.variableLower()).cwiseMin(problem.variableUpper());
  double f = 0.0;
  const nlopt_result code = nlopt_optimize(opt.get(), x.data(), &f);
  if (c.error) std::rethrow_exception(c.error);

  result.x = x;
  result.objective = problem.objective(x);
  problem.constraints(x, result.g);
  result.iterations = nlopt_get_numevals(opt.get());
  std::string worst;
  const double violation = constraintViolation(problem, x, result.g, &worst);
  const bool feasible = violation <= settings_.feasibility_tolerance;
  result.solver_status = resultName(code);

  switch (code) {
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
      result.status = SolveStatus::MaxIterations;
      break;
    case NLOPT_INVALID_ARGS:
      result.status = SolveStatus::InvalidInput;
      break;
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      result.status = feasible ? SolveStatus::Success : SolveStatus::Infeasible;
      break;
    default:
      result.status = feasible ? SolveStatus::NumericalError : SolveStatus::Infeasible;
      break;
  }
  if (!feasible) {
    std::ostringstream os;
    os << "; final iterate infeasible by " << violation << ": " << worst;
    result.solver_status += os.str();
  }
  // Derivative-free runs may face problems without derivatives: no estimate for them.
  if (settings_.estimate_multipliers && usesGradients(algorithm) && feasible &&
      result.status != SolveStatus::InvalidInput) {
    estimateMultipliers(problem, settings_, result);
  } else {
    result.has_multipliers = false;
  }
}

}  // namespace octane::solvers
