#pragma once
/// @file
/// Exact solver for small dense convex QPs with equalities, simple bounds and (optionally)
/// general two-sided inequality rows:
///
///     min  1/2 s^T H s + g^T s   s.t.  A_eq s = b_eq,  lb <= s <= ub,  c_lo <= C s <= c_hi
///
/// H needs to be positive definite only on the null space of A_eq. The method is the dual active-set
/// method of Goldfarb and Idnani: it starts from the minimiser on the equality manifold and adds
/// violated bounds one at a time while keeping the multipliers of active bounds non-negative, so it
/// ends on the exact active set. If a violated bound cannot be added (no primal direction and no
/// multiplier that can shrink), the multipliers form a certificate that no s meets the bounds and
/// the equalities together, and the solver reports Infeasible with that bound. Every workspace is
/// sized at construction; solve() does not allocate.

#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "octane/core/types.hpp"

namespace octane::solvers {

/// Settings of DenseQpSolver.
struct DenseQpSettings {
  /// Cap on active-set changes (bound additions plus removals) per solve.
  int max_iterations = 500;
  /// A bound counts as violated when it is exceeded by more than this (absolute, in units of s).
  double bound_tolerance = 1e-10;
  /// Equality rows that are linear combinations of earlier rows are accepted when their residual
  /// at the solution is below this (absolute); above it the equalities are inconsistent.
  double equality_tolerance = 1e-9;
  /// Relative threshold below which a constraint normal counts as linearly dependent on the
  /// active ones.
  double dependency_tolerance = 1e-11;
  /// Start from the active bounds of the previous solve (same sizes), see DenseQpSolver::solve.
  bool warm_start = true;
  /// Throws octane::Error naming the first bad field.
  void validate() const;
};

/// Outcome of DenseQpSolver::solve.
enum class DenseQpStatus {
  Success,        ///< the exact solution is in solution()
  Infeasible,     ///< no s meets the constraints; see infeasibleReason()
  MaxIterations,  ///< the iteration cap was reached; solution() is the last iterate
};

/// Why a problem is infeasible.
enum class DenseQpInfeasibility {
  None,
  InconsistentEqualities,  ///< A_eq s = b_eq has no solution (rank-deficient rows, wrong b_eq)
  BoundsAndEqualities,     ///< the equalities have solutions, but none within the bounds
};

/// Which side of a bound is active.
enum class BoundSide : std::uint8_t { Lower, Upper };

/// One active bound of the solution.
struct ActiveBound {
  Eigen::Index index;  ///< entry of s
  BoundSide side;
};

std::string_view toString(DenseQpStatus status);
std::string_view toString(DenseQpInfeasibility reason);

/// Dense dual active-set QP solver (Goldfarb-Idnani) for n unknowns, m_eq equalities and m_in
/// general inequality rows.
class DenseQpSolver {
 public:
  DenseQpSolver(Eigen::Index n, Eigen::Index m_eq, DenseQpSettings settings = {});
  /// With m_in >= 0 general two-sided rows c_lo <= C s <= c_hi (see the second solve()).
  DenseQpSolver(Eigen::Index n, Eigen::Index m_eq, Eigen::Index m_in, DenseQpSettings settings);

  /// Solves the QP. Bounds may be +-infinity. Throws octane::Error for wrong sizes, non-finite
  /// H, g, A_eq, b_eq, NaN bounds, lb > ub, or an H that is not positive definite on the null
  /// space of A_eq. With warm_start on, the bounds active in the previous successful solve are
  /// put in the working set first (those whose multipliers then come out negative are released),
  /// which typically cuts the iterations to the number of bounds that changed.
  DenseQpStatus solve(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                      const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub);
  /// The same with the general rows c_lo <= C s <= c_hi (C is m_in x n; +-inf sides mean no
  /// limit; c_lo > c_hi or NaN is an error). The first overload leaves every row free.
  DenseQpStatus solve(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                      const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub,
                      const MatrixCRef& C, const VectorCRef& c_lo, const VectorCRef& c_hi);

  /// Forgets the previous active set (the next solve starts cold).
  void resetWarmStart();

  Eigen::Index numVariables() const { return n_; }
  Eigen::Index numEqualities() const { return m_; }
  Eigen::Index numInequalityRows() const { return m_in_; }
  const DenseQpSettings& settings() const { return settings_; }

  DenseQpStatus status() const { return status_; }
  DenseQpInfeasibility infeasibleReason() const { return reason_; }
  /// For Infeasible: the equality row (InconsistentEqualities) or the bound (BoundsAndEqualities)
  /// that could not be added; -1 otherwise.
  Eigen::Index infeasibleIndex() const { return infeasible_index_; }
  /// For BoundsAndEqualities: the side of the bound infeasibleIndex() (or of the row
  /// infeasibleRow()).
  BoundSide infeasibleSide() const { return infeasible_side_; }
  /// For BoundsAndEqualities caused by a general row: that row (infeasibleIndex() is then -1);
  /// -1 otherwise.
  Eigen::Index infeasibleRow() const { return infeasible_row_; }

  /// Solution (the last iterate unless Success).
  const Vector& solution() const { return x_; }
  /// Multipliers y of the equalities and z of the bounds at the solution:
  /// H s + g = A_eq^T y + z, with z_i >= 0 at an active lower bound, z_i <= 0 at an active upper
  /// bound and z_i = 0 on free entries.
  const Vector& equalityMultipliers() const { return y_eq_; }
  const Vector& boundMultipliers() const { return z_bound_; }
  /// The bounds active at the solution (capacity n, no allocation).
  const std::vector<ActiveBound>& activeBounds() const { return active_bounds_; }
  /// Multipliers w of the general rows (H s + g = A_eq^T y + z + C^T w; w_r >= 0 at an active
  /// lower side, <= 0 at an active upper side) and how many rows are active.
  const Vector& rowMultipliers() const { return w_rows_; }
  Eigen::Index activeRowCount() const { return active_rows_; }
  double objective() const { return objective_; }
  /// Active-set changes in the last solve (warm-start additions included).
  int iterations() const { return iterations_; }
  /// Largest violation of the equalities (inf-norm) and of the bounds and general rows at
  /// solution().
  double equalityResidual() const { return eq_residual_; }
  double boundViolation() const { return bound_violation_; }

 private:
  // Constraint ids: [0, m) equality rows; m + i lower bound of s_i; m + n + i upper bound;
  // m + 2n + r lower side of general row r; m + 2n + m_in + r its upper side.
  void checkInputs(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                   const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub) const;
  void factorHessian(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                     const VectorCRef& b_eq);
  void normalTimesJ(Eigen::Index id, const MatrixCRef& A_eq);  // d_ = J^T n_id
  double constraintValue(Eigen::Index id, const MatrixCRef& A_eq, const VectorCRef& b_eq,
                         const VectorCRef& lb, const VectorCRef& ub) const;  // n^T x - b
  bool addConstraint(Eigen::Index id);                 // uses d_; false when dependent
  void dropConstraint(Eigen::Index k);                 // position k in the active list
  void manifoldMinimiser(const VectorCRef& b_active);  // x_, u_ from J_, R_
  void activeRhs(const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub);
  void finish(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
              const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub);

  Eigen::Index n_;
  Eigen::Index m_;
  Eigen::Index m_in_ = 0;
  DenseQpSettings settings_;
  Matrix C_;  // general rows of the current solve (copied: m_in x n)
  Vector c_lo_;
  Vector c_hi_;
  Vector w_rows_;
  Eigen::Index active_rows_ = 0;
  Eigen::Index infeasible_row_ = -1;
  DenseQpStatus solveCore(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                          const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub);
  double rowSlack(Eigen::Index id) const;  // general-row id: n^T x - b

  Matrix G_;  // H + rho A^T A
  Vector a_;  // g - rho A^T b
  Eigen::LLT<Matrix> llt_;
  Matrix J_;  // L^-T Q
  Matrix R_;  // upper triangular, first q_ columns used
  Vector d_;
  Vector z_;
  Vector r_;
  Vector u_;  // multipliers of the active constraints (positions 0..q_-1)
  Vector u_trial_;
  Vector x_;
  Vector Jta_;
  Vector y_work_;
  Vector b_active_;
  Vector y_eq_;
  Vector z_bound_;
  Matrix AtA_;
  std::vector<Eigen::Index> active_;        // constraint ids, positions 0..q_-1
  std::vector<Eigen::Index> dependent_eq_;  // equality rows skipped as dependent
  std::vector<Eigen::Index> previous_;      // warm-start bound ids
  std::vector<ActiveBound> active_bounds_;
  Eigen::Index q_ = 0;

  DenseQpStatus status_ = DenseQpStatus::Success;
  DenseQpInfeasibility reason_ = DenseQpInfeasibility::None;
  Eigen::Index infeasible_index_ = -1;
  BoundSide infeasible_side_ = BoundSide::Lower;
  double objective_ = 0.0;
  int iterations_ = 0;
  double eq_residual_ = 0.0;
  double bound_violation_ = 0.0;
};

}  // namespace octane::solvers
