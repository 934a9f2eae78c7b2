#include "octane/core/nlp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <vector>

#include "octane/core/error.hpp"

namespace octane {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void checkBounds(const std::string& what, const VectorCRef& lower, const VectorCRef& upper) {
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i]) {
      std::ostringstream os;
      os << what << " " << i << ": expected lower <= upper (no NaN), got lower " << lower[i]
         << ", upper " << upper[i];
      throw Error(os.str());
    }
  }
}

void checkPattern(const std::string& what, const SparsityPattern& p, int rows, int cols,
                  bool lower_triangle) {
  if (p.rows.size() != p.cols.size()) {
    std::ostringstream os;
    os << what << ": " << p.rows.size() << " row indices but " << p.cols.size()
       << " column indices";
    throw Error(os.str());
  }
  // Range and triangle first, then duplicates by sorting (row, column) keys: no per-entry
  // allocation, n log n for the patterns of large transcriptions.
  std::vector<std::int64_t> keys(p.rows.size());
  for (std::size_t k = 0; k < p.rows.size(); ++k) {
    const int r = p.rows[k];
    const int c = p.cols[k];
    if (r < 0 || r >= rows || c < 0 || c >= cols) {
      std::ostringstream os;
      os << what << " entry " << k << " (" << r << ", " << c << "): expected row in [0, " << rows
         << ") and column in [0, " << cols << ")";
      throw Error(os.str());
    }
    if (lower_triangle && c > r) {
      std::ostringstream os;
      os << what << " entry " << k << " (" << r << ", " << c
         << "): expected the lower triangle (row >= column)";
      throw Error(os.str());
    }
    keys[k] = static_cast<std::int64_t>(r) * cols + c;
  }
  std::sort(keys.begin(), keys.end());
  const auto dup = std::adjacent_find(keys.begin(), keys.end());
  if (dup != keys.end()) {
    // Report the second occurrence in the given order, as a linear scan would.
    const int r = static_cast<int>(*dup / cols), c = static_cast<int>(*dup % cols);
    std::size_t first = p.rows.size(), k = 0;
    for (; k < p.rows.size(); ++k) {
      if (p.rows[k] == r && p.cols[k] == c) {
        if (first != p.rows.size()) break;
        first = k;
      }
    }
    std::ostringstream os;
    os << what << " entry " << k << " (" << r << ", " << c << "): duplicate entry";
    throw Error(os.str());
  }
}

}  // namespace

SparsityPattern::SparsityPattern(const std::vector<std::pair<int, int>>& entries) {
  rows.reserve(entries.size());
  cols.reserve(entries.size());
  for (const auto& [r, c] : entries) add(r, c);
}

NlpProblem::NlpProblem(std::string name, int n, int m) : name_(std::move(name)), n_(n), m_(m) {
  if (n < 1 || m < 0) {
    std::ostringstream os;
    os << "NLP '" << name_ << "': expected n >= 1 variables and m >= 0 constraints, got n = " << n
       << ", m = " << m;
    throw Error(os.str());
  }
  const double inf = std::numeric_limits<double>::infinity();
  x_lower_ = Vector::Constant(n, -inf);
  x_upper_ = Vector::Constant(n, inf);
  g_lower_ = Vector::Constant(m, -inf);
  g_upper_ = Vector::Constant(m, inf);
  x0_ = Vector::Zero(n);
  last_x_ = Vector::Zero(n);
}

void NlpProblem::setInitialGuess(const VectorCRef& x0) {
  requireSize("NLP '" + name_ + "' initial guess", x0.size(), n_);
  requireFinite("NLP '" + name_ + "' initial guess", x0);
  x0_ = x0;
}

void NlpProblem::setVariableBounds(const VectorCRef& lower, const VectorCRef& upper) {
  requireSize("NLP '" + name_ + "' variable lower bounds", lower.size(), n_);
  setVariableBounds(0, lower, upper);
}

void NlpProblem::setVariableBounds(int start, const VectorCRef& lower, const VectorCRef& upper) {
  const std::string what = "NLP '" + name_ + "' variable bounds";
  requireSize(what + " (upper vs lower)", upper.size(), lower.size());
  if (start < 0 || start + lower.size() > n_) {
    std::ostringstream os;
    os << what << ": segment [" << start << ", " << start + lower.size()
       << ") does not fit in n = " << n_;
    throw Error(os.str());
  }
  checkBounds(what + " of variable", lower, upper);
  x_lower_.segment(start, lower.size()) = lower;
  x_upper_.segment(start, upper.size()) = upper;
}

void NlpProblem::setConstraintBounds(const VectorCRef& lower, const VectorCRef& upper) {
  requireSize("NLP '" + name_ + "' constraint lower bounds", lower.size(), m_);
  setConstraintBounds(0, lower, upper);
}

void NlpProblem::setConstraintBounds(int start, const VectorCRef& lower, const VectorCRef& upper) {
  const std::string what = "NLP '" + name_ + "' constraint bounds";
  requireSize(what + " (upper vs lower)", upper.size(), lower.size());
  if (start < 0 || start + lower.size() > m_) {
    std::ostringstream os;
    os << what << ": segment [" << start << ", " << start + lower.size()
       << ") does not fit in m = " << m_;
    throw Error(os.str());
  }
  checkBounds(what + " of row", lower, upper);
  g_lower_.segment(start, lower.size()) = lower;
  g_upper_.segment(start, upper.size()) = upper;
}

void NlpProblem::setJacobianPattern(SparsityPattern pattern) {
  checkPattern("NLP '" + name_ + "' Jacobian pattern", pattern, m_, n_, false);
  jacobian_pattern_ = std::move(pattern);
}

void NlpProblem::setHessianPattern(SparsityPattern pattern) {
  checkPattern("NLP '" + name_ + "' Hessian pattern", pattern, n_, n_, true);
  hessian_pattern_ = std::move(pattern);
  has_hessian_ = true;
}

std::string NlpProblem::variableName(int i) const {
  if (i < 0 || i >= n_) {
    throw Error("NLP '" + name_ + "': variable index " + std::to_string(i) + " outside [0, " +
                std::to_string(n_) + ")");
  }
  return doVariableName(i);
}

std::string NlpProblem::constraintName(int i) const {
  if (i < 0 || i >= m_) {
    throw Error("NLP '" + name_ + "': constraint index " + std::to_string(i) + " outside [0, " +
                std::to_string(m_) + ")");
  }
  return doConstraintName(i);
}

std::string NlpProblem::doVariableName(int i) const { return "x[" + std::to_string(i) + "]"; }
std::string NlpProblem::doConstraintName(int i) const { return "g[" + std::to_string(i) + "]"; }

void NlpProblem::doNewPoint(const VectorCRef& /*x*/) {}

void NlpProblem::doHessianValues(const VectorCRef& /*x*/, double /*sigma*/,
                                 const VectorCRef& /*lambda*/, VectorRef /*values*/) {
  throw Error("NLP '" + name_ + "' declared a Hessian pattern but implements no Hessian values");
}

void NlpProblem::checkPoint(const char* what, const VectorCRef& x) const {
  // Only on failure do we build a message: these checks run inside solver iterations.
  if (x.size() != n_) {
    std::ostringstream os;
    os << "NLP '" << name_ << "' " << what << ": expected x of size " << n_ << ", got " << x.size();
    throw Error(os.str());
  }
}

void NlpProblem::notePoint(const VectorCRef& x) {
  if (!has_last_x_ || x != last_x_) {
    last_x_ = x;
    has_last_x_ = true;
    doNewPoint(x);
  }
}

double NlpProblem::objective(const VectorCRef& x) {
  checkPoint("objective", x);
  const auto t0 = Clock::now();
  notePoint(x);
  const double f = doObjective(x);
  stats_.function_time += secondsSince(t0);
  ++stats_.objective_evaluations;
  return f;
}

void NlpProblem::gradient(const VectorCRef& x, VectorRef grad) {
  checkPoint("gradient", x);
  if (grad.size() != n_) {
    throw Error("NLP '" + name_ + "' gradient: output of size " + std::to_string(grad.size()) +
                ", expected " + std::to_string(n_));
  }
  const auto t0 = Clock::now();
  notePoint(x);
  doGradient(x, grad);
  stats_.derivative_time += secondsSince(t0);
  ++stats_.gradient_evaluations;
}

void NlpProblem::constraints(const VectorCRef& x, VectorRef g) {
  checkPoint("constraints", x);
  if (g.size() != m_) {
    throw Error("NLP '" + name_ + "' constraints: output of size " + std::to_string(g.size()) +
                ", expected " + std::to_string(m_));
  }
  const auto t0 = Clock::now();
  notePoint(x);
  doConstraints(x, g);
  stats_.function_time += secondsSince(t0);
  ++stats_.constraint_evaluations;
}

void NlpProblem::jacobianValues(const VectorCRef& x, VectorRef values) {
  checkPoint("Jacobian", x);
  if (values.size() != jacobian_pattern_.nnz()) {
    throw Error("NLP '" + name_ + "' Jacobian: output of size " + std::to_string(values.size()) +
                ", expected nnz = " + std::to_string(jacobian_pattern_.nnz()));
  }
  const auto t0 = Clock::now();
  notePoint(x);
  doJacobianValues(x, values);
  stats_.derivative_time += secondsSince(t0);
  ++stats_.jacobian_evaluations;
}

void NlpProblem::hessianValues(const VectorCRef& x, double sigma, const VectorCRef& lambda,
                               VectorRef values) {
  checkPoint("Hessian", x);
  if (!has_hessian_) {
    throw Error("NLP '" + name_ + "' has no exact Hessian (no Hessian pattern declared)");
  }
  if (lambda.size() != m_ || values.size() != hessian_pattern_.nnz()) {
    throw Error("NLP '" + name_ + "' Hessian: expected lambda of size " + std::to_string(m_) +
                " and output of size " + std::to_string(hessian_pattern_.nnz()) + ", got " +
                std::to_string(lambda.size()) + " and " + std::to_string(values.size()));
  }
  const auto t0 = Clock::now();
  notePoint(x);
  doHessianValues(x, sigma, lambda, values);
  stats_.derivative_time += secondsSince(t0);
  ++stats_.hessian_evaluations;
}

void NlpProblem::validate() const {
  const std::string what = "NLP '" + name_ + "'";
  requireSize(what + " variable lower bounds", x_lower_.size(), n_);
  requireSize(what + " constraint lower bounds", g_lower_.size(), m_);
  checkBounds(what + " variable bounds of variable", x_lower_, x_upper_);
  checkBounds(what + " constraint bounds of row", g_lower_, g_upper_);
  requireSize(what + " initial guess", x0_.size(), n_);
  requireFinite(what + " initial guess", x0_);
  checkPattern(what + " Jacobian pattern", jacobian_pattern_, m_, n_, false);
  if (has_hessian_) checkPattern(what + " Hessian pattern", hessian_pattern_, n_, n_, true);
}

double constraintViolation(const NlpProblem& problem, const VectorCRef& x, const VectorCRef& g,
                           std::string* worst) {
  requireSize("constraintViolation: x", x.size(), problem.n());
  requireSize("constraintViolation: g", g.size(), problem.m());
  double max_violation = 0.0;
  int worst_index = -1;
  bool worst_is_variable = false;
  bool worst_is_upper = false;
  auto scan = [&](const VectorCRef& v, const Vector& lo, const Vector& hi, bool is_variable) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      // NaN counts as infinitely violated: a NaN constraint value is never "satisfied".
      const double below =
          std::isnan(v[i]) ? std::numeric_limits<double>::infinity() : lo[i] - v[i];
      const double above = v[i] - hi[i];
      if (below > max_violation || above > max_violation) {
        worst_is_upper = !(below > above);
        max_violation = std::max(below, above);
        worst_index = static_cast<int>(i);
        worst_is_variable = is_variable;
      }
    }
  };
  scan(x, problem.variableLower(), problem.variableUpper(), true);
  scan(g, problem.constraintLower(), problem.constraintUpper(), false);
  if (worst != nullptr) {
    worst->clear();
    if (worst_index >= 0) {
      std::ostringstream os;
      os.precision(10);  // violations are small: the default 6 digits would print "25 below 25"
      const double value = worst_is_variable ? x[worst_index] : g[worst_index];
      if (worst_is_variable) {
        os << "variable " << worst_index << " '" << problem.variableName(worst_index)
           << "' = " << value;
      } else {
        os << "constraint " << worst_index << " '" << problem.constraintName(worst_index)
           << "' = " << value;
      }
      const Vector& bound =
          worst_is_variable
              ? (worst_is_upper ? problem.variableUpper() : problem.variableLower())
              : (worst_is_upper ? problem.constraintUpper() : problem.constraintLower());
      os << (worst_is_upper ? " above upper bound " : " below lower bound ") << bound[worst_index];
      *worst = os.str();
    }
  }
  return max_violation;
}

void NlpSolver::solve(NlpProblem& problem, NlpResult& result) {
  problem.validate();
  const int n = problem.n();
  const int m = problem.m();
  if (result.x.size() != n || result.g.size() != m || result.lambda.size() != m ||
      result.z_lower.size() != n || result.z_upper.size() != n) {
    result.x = Vector::Zero(n);
    result.g = Vector::Zero(m);
    result.lambda = Vector::Zero(m);
    result.z_lower = Vector::Zero(n);
    result.z_upper = Vector::Zero(n);
    result.has_multipliers = false;
  }
  problem.resetStats();
  const auto t0 = Clock::now();
  doSolve(problem, result);
  result.timing.total = secondsSince(t0);
  result.evaluations = problem.stats();
  result.timing.function_evaluations = result.evaluations.function_time;
  result.timing.derivatives = result.evaluations.derivative_time;
  result.timing.integration =
      result.evaluations.value_integration_time + result.evaluations.sensitivity_integration_time;
  result.timing.solver = std::max(
      0.0, result.timing.total - result.timing.function_evaluations - result.timing.derivatives);
  result.constraint_violation =
      constraintViolation(problem, result.x, result.g, &result.worst_violation);
}

NlpResult NlpSolver::solve(NlpProblem& problem) {
  NlpResult result;
  solve(problem, result);
  return result;
}

DerivativeCheck checkDerivatives(NlpProblem& problem, const VectorCRef& x, const VectorCRef& lambda,
                                 const FiniteDifferenceSettings& settings) {
  settings.validate();
  const int n = problem.n();
  const int m = problem.m();
  requireSize("checkDerivatives(NLP '" + problem.name() + "'): x", x.size(), n);
  requireSize("checkDerivatives(NLP '" + problem.name() + "'): lambda", lambda.size(), m);
  requireFinite("checkDerivatives(NLP '" + problem.name() + "'): x", x);

  DerivativeCheck check;
  auto compare = [&](const char* what, int i, int j, double analytic, double numeric) {
    const double err = std::abs(analytic - numeric) / std::max(1.0, std::abs(numeric));
    if (err > check.max_error) {
      check.max_error = err;
      std::ostringstream os;
      os << what << "(" << i << "," << j << "): analytic " << analytic << ", numeric " << numeric;
      check.worst = os.str();
    }
  };

  const SparsityPattern& jp = problem.jacobianPattern();
  auto denseJacobian = [&](const VectorCRef& z) {
    Vector values(jp.nnz());
    problem.jacobianValues(z, values);
    Matrix J = Matrix::Zero(m, n);
    for (int k = 0; k < jp.nnz(); ++k) J(jp.rows[k], jp.cols[k]) = values[k];
    return J;
  };
  // grad f + J^T lambda: its derivative is the Lagrangian's Hessian (sigma = 1).
  auto lagrangianGradient = [&](const VectorCRef& z) {
    Vector grad(n);
    problem.gradient(z, grad);
    if (m > 0) grad.noalias() += denseJacobian(z).transpose() * lambda;
    return grad;
  };

  Vector grad(n);
  problem.gradient(x, grad);
  const Matrix J = denseJacobian(x);
  const Vector lgrad = lagrangianGradient(x);
  Matrix H_num(n, n);
  Vector z = x;
  Vector gp(m), gm(m);
  for (int j = 0; j < n; ++j) {
    const double h = settings.relative_step * std::max(1.0, std::abs(x[j]));
    z[j] = x[j] + h;
    const double fp = problem.objective(z);
    problem.constraints(z, gp);
    const Vector lp = problem.hasExactHessian() ? lagrangianGradient(z) : Vector();
    z[j] = x[j] - h;
    const double fm = problem.objective(z);
    problem.constraints(z, gm);
    const Vector lm = problem.hasExactHessian() ? lagrangianGradient(z) : Vector();
    z[j] = x[j];
    compare("gradient", 0, j, grad[j], (fp - fm) / (2.0 * h));
    for (int i = 0; i < m; ++i) compare("jacobian", i, j, J(i, j), (gp[i] - gm[i]) / (2.0 * h));
    if (problem.hasExactHessian()) H_num.col(j) = (lp - lm) / (2.0 * h);
  }
  if (problem.hasExactHessian()) {
    const SparsityPattern& hp = problem.hessianPattern();
    Vector values(hp.nnz());
    problem.hessianValues(x, 1.0, lambda, values);
    Matrix H = Matrix::Zero(n, n);
    for (int k = 0; k < hp.nnz(); ++k) H(hp.rows[k], hp.cols[k]) = values[k];
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) {
        compare("hessian", i, j, H(i, j), 0.5 * (H_num(i, j) + H_num(j, i)));
      }
    }
  }
  check.passed = check.max_error <= settings.tolerance;
  return check;
}

}  // namespace octane
