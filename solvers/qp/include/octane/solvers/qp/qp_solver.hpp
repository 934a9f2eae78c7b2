#pragma once
/// @file
/// The one interface of every LTV-MPC QP backend: settings, result and LtvQpSolver.

#include <functional>
#include <memory>
#include <string_view>

#include "octane/core/controller.hpp"
#include "octane/core/types.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"

namespace octane::solvers {

/// Settings shared by the interior-point backends. Primal and complementarity tolerances are
/// absolute, in the units of the problem data (scale the problem so that its entries are of order
/// one); the stationarity tolerance is relative (docs/qp.md).
struct QpSettings {
  int max_iterations = 50;
  /// Max-norm of the Lagrangian gradient, relative to max(1, max-norm of its cost part, max-norm
  /// of its multiplier part).
  double tol_stationarity = 1e-9;
  double tol_primal = 1e-9;           ///< max-norm of dynamics, equality and bound residuals
  double tol_complementarity = 1e-9;  ///< largest product s_i lambda_i of a bound row
  /// Relative tolerance of the Farkas certificate of infeasibility (see docs/qp.md): the problem
  /// is reported infeasible when the dual iterate proves that no feasible point has a 1-norm
  /// below 1 / tol_infeasibility.
  double tol_infeasibility = 1e-9;
  bool warm_start = false;  ///< start from the previous solution of this solver
  /// Before the interior point, solve the QP without its inequality rows (one Newton system,
  /// i.e. one factorisation). If that minimiser satisfies every row to tol_primal, it is the QP's
  /// solution (every bound multiplier zero) and the interior point is skipped; otherwise the
  /// interior point runs as usual, and the check is skipped on later solves until a solution
  /// has no active row again (docs/qp.md, "Unconstrained check"). Pays off when the bounds are
  /// mostly inactive (MPC away from its limits); costs one factorisation per miss.
  bool try_unconstrained = false;
  /// With warm_start: when the previous solution has active rows, first solve the QP with those
  /// rows held at their bounds (one factorisation and a few solves of an augmented-Lagrangian
  /// refinement). If that point meets all three tolerances with the implied multipliers (signs
  /// included), it is the QP's solution and the interior point is skipped; otherwise the interior
  /// point runs from the previous iterate as usual (docs/qp.md, "Active-set check"). Pays off in
  /// MPC at the limits, where the active set changes little from one solve to the next; costs
  /// about one factorisation per miss.
  bool try_active_set = false;
  double warm_start_push = 1e-2;  ///< slacks and bound multipliers are lifted to at least this
  double initial_slack = 1.0;     ///< cold start: minimum slack and bound multiplier
  double step_fraction = 0.995;   ///< fraction of the step to the boundary taken
  /// Sparse-KKT backend only: quasi-definite regularisation (+delta on the primal block, -delta
  /// on the dual block); iterative refinement against the unregularised matrix removes its effect.
  double kkt_regularization = 1e-9;
  int refinement_steps = 3;
  /// Throws octane::Error naming the first field out of range.
  void validate() const;
};

/// Outcome of one QP solve. Sized by the solver on its first use; reusing it does not allocate.
struct QpResult {
  SolveStatus status = SolveStatus::InvalidInput;
  /// Newton systems factorised by the path that produced the answer (interior-point iterations,
  /// 1 for the unconstrained check, the passes of the active-set check)
  int iterations = 0;
  /// Whether the solution came from QpSettings::try_unconstrained's check (iterations = 1).
  bool unconstrained = false;
  /// Whether the solution came from QpSettings::try_active_set's check (iterations = its passes).
  bool active_set = false;
  /// Factorisations spent by a check (unconstrained or active-set) whose candidate was rejected
  /// before the interior point ran; not included in iterations.
  int discarded_factorisations = 0;
  double stationarity_residual = 0.0;  ///< max-norm of the Lagrangian gradient
  double primal_residual = 0.0;        ///< max-norm of equality and bound residuals
  double duality_gap = 0.0;            ///< s^T lambda (the primal-dual gap of a QP)
  double objective = 0.0;              ///< cost including the constant of the output term
  Matrix x;                            ///< states, column k = x_k (nx x N+1)
  Matrix u;                            ///< inputs, column k = u_k (nu x N)
  Matrix costate;        ///< dynamics multipliers, column k for x_{k+1} = ... (nx x N)
  Matrix eq_multiplier;  ///< stage equality multipliers (ne x N)
  /// Bound multipliers, signed: > 0 when the upper side is active, < 0 for the lower side.
  Matrix input_multiplier;         ///< nu x N
  Matrix state_multiplier;         ///< nx x N+1 (zero when there are no state bounds)
  Matrix row_multiplier;           ///< ng x N
  Vector terminal_row_multiplier;  ///< ng_terminal
  /// When status is Infeasible: the row carrying the largest certificate multiplier (a
  /// constraint in the contradiction); name it with LtvQp::rowName.
  QpRowId infeasible_row;
};

/// One QP backend. Sized for fixed dimensions at construction; solve() validates the problem,
/// then runs the backend. After the first call on a result, solve() does not allocate.
class LtvQpSolver {
 public:
  virtual ~LtvQpSolver() = default;
  LtvQpSolver(const LtvQpSolver&) = delete;
  LtvQpSolver& operator=(const LtvQpSolver&) = delete;

  const LtvQpDimensions& dims() const noexcept { return dims_; }
  const QpSettings& settings() const noexcept { return settings_; }
  /// Validates and replaces the settings.
  void setSettings(const QpSettings& settings);
  /// Backend name for logs and tables ("riccati_ipm", "sparse_kkt_ipm").
  virtual std::string_view name() const noexcept = 0;

  /// Solves qp into result. Throws octane::Error if qp's dimensions differ from this solver's or
  /// its data is malformed; every other outcome is reported through result.status.
  void solve(const LtvQp& qp, QpResult& result);
  /// Forgets the stored iterate: the next solve starts cold even with warm_start on.
  void resetWarmStart() { doResetWarmStart(); }
  /// Shifts the stored iterate one stage forward (the MPC warm start: stage k takes stage k+1,
  /// the last stage is repeated).
  void shiftWarmStart() { doShiftWarmStart(); }

 protected:
  LtvQpSolver(const LtvQpDimensions& dims, const QpSettings& settings);
  virtual void doSolve(const LtvQp& qp, QpResult& result) = 0;
  virtual void doResetWarmStart() = 0;
  virtual void doShiftWarmStart() = 0;

 private:
  LtvQpDimensions dims_;
  QpSettings settings_;
};

/// Makes an LTV-QP backend of the given dimensions and settings: how a formulation that solves
/// LTV QPs (the qLPV-NMPC) takes its solver without naming one. riccatiIpmSolverFactory()
/// (solvers/qp) and sparseKktIpmSolverFactory() (solvers/sparse, SuiteSparse) are octane's.
using LtvQpSolverFactory = std::function<std::unique_ptr<LtvQpSolver>(const LtvQpDimensions& dims,
                                                                      const QpSettings& settings)>;

}  // namespace octane::solvers
