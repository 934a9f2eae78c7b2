#pragma once
/// @file
/// Nonlinear programs in octane's own types, and the interface of the solvers that take them:
///
///   min_x f(x)   s.t.   x_lower <= x <= x_upper,   g_lower <= g(x) <= g_upper.
///
/// A row with g_lower == g_upper is an equality; infinite bounds are allowed. Sizes, bounds and
/// the sparsity patterns of the constraint Jacobian (and, when the problem provides it, of the
/// lower triangle of the Lagrangian's Hessian) are declared once by the derived problem; values
/// are written per iteration into arrays the solver allocated once:
/// @code
///   class MyNlp final : public octane::NlpProblem {
///    public:
///     MyNlp() : NlpProblem("my nlp", 2, 1) {
///       setVariableBounds(lower, upper);
///       setConstraintBounds(g_lower, g_upper);
///       setJacobianPattern({{0, 0}, {0, 1}});
///       setInitialGuess(x0);
///     }
///    protected:
///     double doObjective(const VectorCRef& x) override;
///     ...
///   };
///   octane::solvers::IpoptSolver solver;
///   octane::NlpResult result = solver.solve(nlp);
/// @endcode
/// The public evaluation functions are non-virtual: they check sizes, time the call and tell the
/// problem when the point changed (doNewPoint()), then call the protected virtual do*() that a
/// problem implements. Solvers only ever see this interface.
///
/// Multipliers follow Ipopt's convention: at a KKT point
///   grad f(x) + J(x)^T lambda - z_lower + z_upper = 0,   z_lower >= 0,  z_upper >= 0,
/// so lambda_i > 0 means the upper bound of row i pushes back, lambda_i < 0 the lower one.

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/core/types.hpp"

namespace octane {

/// Structurally non-zero entries of a sparse matrix, as (row, col) pairs in a fixed order; value
/// arrays are written in this same order.
struct SparsityPattern {
  SparsityPattern() = default;
  /// From (row, col) pairs: setJacobianPattern({{0, 0}, {1, 0}, {1, 1}}).
  SparsityPattern(
      std::initializer_list<std::pair<int, int>> entries)  // NOLINT: implicit on purpose
      : SparsityPattern(std::vector<std::pair<int, int>>(entries)) {}
  SparsityPattern(const std::vector<std::pair<int, int>>& entries);  // NOLINT: implicit on purpose
  void add(int row, int col) {
    rows.push_back(row);
    cols.push_back(col);
  }
  int nnz() const noexcept { return static_cast<int>(rows.size()); }

  std::vector<int> rows;
  std::vector<int> cols;
};

/// Counts and times of the evaluations a solver asked for, accumulated since resetStats().
/// "Function" time is objective and constraint values, "derivative" time gradient, Jacobian and
/// Hessian; a problem that integrates ODEs also reports how much of both was integration.
struct NlpEvaluationStats {
  int objective_evaluations = 0;
  int gradient_evaluations = 0;
  int constraint_evaluations = 0;
  int jacobian_evaluations = 0;
  int hessian_evaluations = 0;
  double function_time = 0.0;    ///< seconds in objective and constraint values
  double derivative_time = 0.0;  ///< seconds in gradient, Jacobian and Hessian values
  /// Parts of function_time and derivative_time spent integrating ODEs (problem-reported).
  double value_integration_time = 0.0;
  double sensitivity_integration_time = 0.0;
};

/// An NLP: dimensions, bounds, sparsity and initial guess held here; values from the derived class.
class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  NlpProblem(const NlpProblem&) = delete;
  NlpProblem& operator=(const NlpProblem&) = delete;

  const std::string& name() const noexcept { return name_; }
  /// Number of variables.
  int n() const noexcept { return n_; }
  /// Number of constraint rows.
  int m() const noexcept { return m_; }

  const Vector& variableLower() const noexcept { return x_lower_; }
  const Vector& variableUpper() const noexcept { return x_upper_; }
  const Vector& constraintLower() const noexcept { return g_lower_; }
  const Vector& constraintUpper() const noexcept { return g_upper_; }
  const Vector& initialGuess() const noexcept { return x0_; }
  /// Sets the point a solve starts from (size n, finite; otherwise octane::Error).
  void setInitialGuess(const VectorCRef& x0);

  const SparsityPattern& jacobianPattern() const noexcept { return jacobian_pattern_; }
  /// True when the problem declared a Hessian pattern, i.e. hessianValues() is exact.
  bool hasExactHessian() const noexcept { return has_hessian_; }
  /// Lower triangle (row >= col) of the Lagrangian's Hessian; empty unless hasExactHessian().
  const SparsityPattern& hessianPattern() const noexcept { return hessian_pattern_; }

  /// Names for diagnostics ("x_14[cart position]", "continuity node 3 [pole angle]").
  std::string variableName(int i) const;
  std::string constraintName(int i) const;

  /// f(x).
  double objective(const VectorCRef& x);
  /// grad f(x) into grad (size n).
  void gradient(const VectorCRef& x, VectorRef grad);
  /// g(x) into g (size m).
  void constraints(const VectorCRef& x, VectorRef g);
  /// Jacobian values in jacobianPattern() order into values (size nnz).
  void jacobianValues(const VectorCRef& x, VectorRef values);
  /// Values of the lower triangle of sigma * hess f + sum_i lambda_i hess g_i, in
  /// hessianPattern() order. Throws octane::Error when the problem has no exact Hessian.
  void hessianValues(const VectorCRef& x, double sigma, const VectorCRef& lambda, VectorRef values);

  /// Throws octane::Error naming the first offender: bounds crossed or NaN, initial guess not
  /// finite, pattern entries out of range, a Hessian entry above the diagonal. Solvers call it
  /// before every solve.
  void validate() const;

  const NlpEvaluationStats& stats() const noexcept { return stats_; }
  void resetStats() noexcept { stats_ = NlpEvaluationStats{}; }

 protected:
  /// Throws octane::Error unless n >= 1 and m >= 0. Bounds default to +-infinity, the initial
  /// guess to zero, the Jacobian pattern to empty (so a problem with m > 0 must set it).
  NlpProblem(std::string name, int n, int m);

  /// lower <= upper entrywise, sizes n; NaN rejected, infinities allowed.
  void setVariableBounds(const VectorCRef& lower, const VectorCRef& upper);
  /// Changes the bounds of variables [start, start + size) only (e.g. a measured initial state).
  void setVariableBounds(int start, const VectorCRef& lower, const VectorCRef& upper);
  void setConstraintBounds(const VectorCRef& lower, const VectorCRef& upper);
  void setConstraintBounds(int start, const VectorCRef& lower, const VectorCRef& upper);
  /// Entries must lie in [0, m) x [0, n); duplicates are rejected.
  void setJacobianPattern(SparsityPattern pattern);
  /// Entries must lie in the lower triangle of n x n; duplicates are rejected.
  void setHessianPattern(SparsityPattern pattern);
  /// Lets a problem that integrates ODEs report that part of its evaluation time.
  /// sensitivities: whether the integration also computed sensitivities (a derivative call).
  void addIntegrationTime(double seconds, bool sensitivities) noexcept {
    (sensitivities ? stats_.sensitivity_integration_time : stats_.value_integration_time) +=
        seconds;
  }

  /// Called before any evaluation at a point different from the previous one, so that a problem
  /// can invalidate what it cached (work itself belongs in the do*() that needs it, so that the
  /// time split stays honest).
  virtual void doNewPoint(const VectorCRef& x);
  virtual double doObjective(const VectorCRef& x) = 0;
  virtual void doGradient(const VectorCRef& x, VectorRef grad) = 0;
  virtual void doConstraints(const VectorCRef& x, VectorRef g) = 0;
  virtual void doJacobianValues(const VectorCRef& x, VectorRef values) = 0;
  /// Only called when a Hessian pattern was declared.
  virtual void doHessianValues(const VectorCRef& x, double sigma, const VectorCRef& lambda,
                               VectorRef values);
  /// Defaults "x[i]" and "g[i]".
  virtual std::string doVariableName(int i) const;
  virtual std::string doConstraintName(int i) const;

 private:
  void notePoint(const VectorCRef& x);
  void checkPoint(const char* what, const VectorCRef& x) const;

  std::string name_;
  int n_;
  int m_;
  Vector x_lower_;
  Vector x_upper_;
  Vector g_lower_;
  Vector g_upper_;
  Vector x0_;
  SparsityPattern jacobian_pattern_;
  SparsityPattern hessian_pattern_;
  bool has_hessian_ = false;
  Vector last_x_;
  bool has_last_x_ = false;
  NlpEvaluationStats stats_;
};

/// Wall-clock split of one NLP solve, in seconds: total = function + derivatives + solver.
struct NlpTiming {
  double total = 0.0;
  double function_evaluations = 0.0;  ///< objective and constraint values
  double derivatives = 0.0;           ///< gradient, Jacobian, Hessian
  double integration = 0.0;           ///< part of the two above spent integrating ODEs
  double solver = 0.0;                ///< the solver's own work (linear algebra, line search, ...)
};

/// Everything a solve returns.
struct NlpResult {
  SolveStatus status = SolveStatus::InvalidInput;
  /// The solver's own status name ("Solve_Succeeded", "NLOPT_XTOL_REACHED"), plus detail.
  std::string solver_status;
  Vector x;  ///< final iterate, size n
  double objective = 0.0;
  Vector g;        ///< g(x), size m
  Vector lambda;   ///< constraint multipliers, size m (sign convention in the file comment)
  Vector z_lower;  ///< variable lower-bound multipliers, size n, >= 0
  Vector z_upper;  ///< variable upper-bound multipliers, size n, >= 0
  /// False when the solver does not return multipliers and they were not estimated.
  bool has_multipliers = false;
  /// Largest violation of a variable bound or constraint bound at x, and which one.
  double constraint_violation = 0.0;
  std::string worst_violation;
  int iterations = 0;
  NlpEvaluationStats evaluations;
  NlpTiming timing;
};

/// Largest violation max(lower - v, v - upper, 0) over variable bounds and constraint rows at
/// (x, g); worst names it ("g[3] 'continuity node 2' = 1.2 above upper 1.0"), empty if none.
double constraintViolation(const NlpProblem& problem, const VectorCRef& x, const VectorCRef& g,
                           std::string* worst = nullptr);

/// A solver of NlpProblems. solve() validates the problem (octane::Error on bad input), sizes
/// the result, times the solve and fills the time split and the constraint violation; solver
/// failures are reported in result.status, never thrown.
class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  const std::string& name() const noexcept { return name_; }

  /// Solves from problem.initialGuess(). result may hold a previous result of a problem of the
  /// same size: solvers with warm starts enabled take their initial multipliers from it.
  void solve(NlpProblem& problem, NlpResult& result);
  NlpResult solve(NlpProblem& problem);

 protected:
  explicit NlpSolver(std::string name) : name_(std::move(name)) {}
  /// Fills status, solver_status, x, objective, g, multipliers and iterations. result arrives
  /// sized (x, g, lambda, z_*) and holding the previous values.
  virtual void doSolve(NlpProblem& problem, NlpResult& result) = 0;

 private:
  std::string name_;
};

/// Finite-difference check of an NLP's gradient and Jacobian, and (when the Hessian is exact) of
/// the Lagrangian's Hessian with multipliers lambda (sigma = 1) against differences of
/// grad f + J^T lambda. Same step and tolerance rules as the model checks.
DerivativeCheck checkDerivatives(NlpProblem& problem, const VectorCRef& x, const VectorCRef& lambda,
                                 const FiniteDifferenceSettings& settings = {});

}  // namespace octane
