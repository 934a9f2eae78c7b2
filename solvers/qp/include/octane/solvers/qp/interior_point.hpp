#pragma once
/// @file
/// The primal-dual interior-point method (Mehrotra predictor-corrector) shared by the QP
/// backends. A backend supplies only the linear algebra of the Newton step (NewtonStepSolver):
/// the Riccati recursion in riccati_ipm.hpp or the sparse KKT factorisation in solvers/sparse.

#include <vector>

#include "octane/solvers/qp/ltv_qp.hpp"
#include "octane/solvers/qp/qp_solver.hpp"

namespace octane::solvers {

/// The equality-constrained LQ problem of one Newton step, with the barrier terms condensed into
/// the Hessian:
/// @code
///   min sum_k 1/2 [dx;du]^T [Hxx Hux^T; Hux Huu] [dx;du] + gx^T dx + gu^T du + 1/2 dx_N^T Hxx_N dx_N + gx_N^T dx_N
///   s.t. dx_0 = 0,  dx_{k+1} = A_k dx_k + B_k du_k + c_k,  E_k dx_k + F_k du_k = f_k
/// @endcode
/// with A, B, E, F from the LtvQp. Column / element k belongs to stage k.
struct NewtonSystem {
  explicit NewtonSystem(const LtvQpDimensions& dims);
  std::vector<Matrix> Hxx;  ///< N+1 blocks nx x nx
  std::vector<Matrix> Hux;  ///< N blocks nu x nx
  std::vector<Matrix> Huu;  ///< N blocks nu x nu
  /// Diagonals added to Hxx and Huu (the bound rows' barrier terms and any regularisation): the
  /// system's Hessian blocks are Hxx[k] + diag(dxx.col(k)) and Huu[k] + diag(duu.col(k)).
  Matrix dxx;  ///< nx x N+1
  Matrix duu;  ///< nu x N
  Matrix gx;   ///< nx x N+1
  Matrix gu;   ///< nu x N
  Matrix c;    ///< nx x N
  Matrix f;    ///< ne x N
};

/// Solution of a NewtonSystem: steps and the multipliers of its equality constraints.
struct NewtonStep {
  explicit NewtonStep(const LtvQpDimensions& dims);
  Matrix dx;   ///< nx x N+1 (column 0 is zero)
  Matrix du;   ///< nu x N
  Matrix dpi;  ///< nx x N, multiplier of dx_{k+1} = ...
  Matrix dnu;  ///< ne x N, multiplier of the stage equalities
};

/// The linear algebra of a backend. factor() (or factorAndSolve()) is called once per IPM
/// iteration with the matrices of the system, solve() one or more times with new vectors. None
/// may allocate.
class NewtonStepSolver {
 public:
  virtual ~NewtonStepSolver() = default;
  /// Returns false if the system is singular or indefinite in a way the backend cannot handle.
  virtual bool factor(const LtvQp& qp, const NewtonSystem& system) = 0;
  /// Returns false on numerical failure. Uses the matrices of the last factor() call.
  virtual bool solve(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step) = 0;
  /// factor() then solve() with the same system, in one call: a backend may interleave the two
  /// (the Riccati backend solves each stage right after factoring it, while its data is in
  /// cache). The result equals the two calls' (the default is exactly them). Returns false when
  /// either would.
  virtual bool factorAndSolve(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step) {
    return factor(qp, system) && solve(qp, system, step);
  }
};

/// Mehrotra predictor-corrector interior-point method on an LtvQp with all workspace sized at
/// construction. Keeps its last iterate for warm starts.
class InteriorPointEngine {
 public:
  explicit InteriorPointEngine(const LtvQpDimensions& dims);
  /// qp must have this engine's dimensions and be valid (LtvQpSolver::solve checks both).
  void solve(const LtvQp& qp, const QpSettings& settings, NewtonStepSolver& backend,
             QpResult& result);
  void resetWarmStart() noexcept {
    have_iterate_ = false;
    try_unconstrained_next_ = true;
  }
  void shiftWarmStart();

 private:
  void foldCost(const LtvQp& qp);
  bool setBounds(const LtvQp& qp, QpResult& result);
  void coldStart(const LtvQp& qp, const QpSettings& settings);
  void warmStart(const LtvQp& qp, const QpSettings& settings);
  void rowValues(const LtvQp& qp, const Matrix& X, const Matrix& U, Vector& out) const;
  void computeRowValues(const LtvQp& qp);
  void computeResiduals(const LtvQp& qp);
  double certificateValue(const LtvQp& qp) const;
  /// Row terms of the Newton Hessian: the barrier's, none (the QP without its rows), or the
  /// diagonal already in diag_ (the active-set check's penalty).
  enum class RowTerms { Barrier, None, Given };
  void buildHessian(const LtvQp& qp, RowTerms terms = RowTerms::Barrier);
  /// sys_.gx, sys_.gu -= C^T w for row weights w (one entry per row of the layout).
  void subtractRowsTransposed(const LtvQp& qp, const Vector& w);
  /// The gradient, dynamics and equality vectors of the Newton system whose solution is the
  /// absolute point (x, u) rather than a step (the unconstrained and active-set checks).
  void absoluteSystem(const LtvQp& qp);
  bool solveActiveSet(const LtvQp& qp, const QpSettings& settings, NewtonStepSolver& backend,
                      QpResult& result);
  bool solveUnconstrained(const LtvQp& qp, const QpSettings& settings, NewtonStepSolver& backend,
                          QpResult& result);
  struct Measures {
    double stationarity, primal, gap, worst_pair, stationarity_scale;
    /// All three tolerances of settings are met.
    bool converged(const QpSettings& settings) const {
      return stationarity <= settings.tol_stationarity * stationarity_scale &&
             primal <= settings.tol_primal && worst_pair <= settings.tol_complementarity;
    }
  };
  Measures measure() const;
  bool hasActiveRow() const;
  void buildGradient(const LtvQp& qp, bool corrector, double sigma_mu);
  void recoverBoundSteps(const LtvQp& qp);
  bool factorWithRetry(NewtonStepSolver& backend, const LtvQp& qp, NewtonStep* step = nullptr);
  double maxStep() const;
  double objective(const LtvQp& qp);
  void fillResult(const LtvQp& qp, QpResult& result);
  void locateInfeasibleRow(QpResult& result) const;
  QpRowId rowId(int flat_row, bool upper) const;

  LtvQpDimensions d_;
  int nxb_ = 0;  // state-bound rows per stage (nx or 0)
  int m_stage_ = 0;
  int m_total_ = 0;
  bool have_iterate_ = false;
  bool try_unconstrained_next_ = true;  // the last solution had no active row

  // Folded cost (output term added). Without general rows the Newton system's blocks are the
  // cost itself (the bound rows add only diagonals): Q_, S_, R_ stay empty and costQ() etc. are
  // sys_'s blocks, so that no iteration copies them.
  bool dense_rows_ = false;
  std::vector<Matrix> Q_, S_, R_;
  std::vector<Matrix>& costQ() { return dense_rows_ ? Q_ : sys_.Hxx; }
  std::vector<Matrix>& costS() { return dense_rows_ ? S_ : sys_.Hux; }
  std::vector<Matrix>& costR() { return dense_rows_ ? R_ : sys_.Huu; }
  const std::vector<Matrix>& costQ() const { return dense_rows_ ? Q_ : sys_.Hxx; }
  const std::vector<Matrix>& costS() const { return dense_rows_ ? S_ : sys_.Hux; }
  const std::vector<Matrix>& costR() const { return dense_rows_ ? R_ : sys_.Huu; }
  Matrix qx_, ru_;
  double cost_constant_ = 0.0;
  // iterate
  Matrix x_, u_, pi_, nu_;
  Vector s_l_, s_u_, lam_l_, lam_u_;
  // bounds and their masks (1 = finite bound)
  Vector lo_, hi_, mask_l_, mask_u_;
  int m_active_ = 0;
  // row values v = C w and residuals
  Vector v_;
  Matrix rLx_, rLu_, rdyn_, req_;
  Vector rsl_, rsu_;
  Matrix dualx_, dualu_;  // the multiplier part of the Lagrangian gradient (certificate)
  // Newton data
  NewtonSystem sys_;
  NewtonStep step_;
  Vector dv_, ds_l_, ds_u_, dlam_l_, dlam_u_;
  Vector ds_l_aff_, ds_u_aff_, dlam_l_aff_, dlam_u_aff_;
  Vector beta_, diag_, rcl_, rcu_;
  Vector tmp_nx_, tmp_nu_;
  Matrix WC_, WD_, DG_, DH_, DGN_;
  Vector ze_, wz_;
  // active-set check: the guessed active sides (1 = active), the multiplier estimates of the
  // augmented-Lagrangian refinement, and the iterate kept aside while a candidate is judged
  Vector act_l_, act_u_, y_;
  Matrix x_keep_, u_keep_, pi_keep_, nu_keep_;
  Vector s_l_keep_, s_u_keep_, lam_l_keep_, lam_u_keep_;
};

}  // namespace octane::solvers
