#pragma once
/// @file
/// Control allocation: distribute the effort S over redundant actuators and contact wrenches so
/// that the equations of motion E S = e hold (paper eqs 24-32).
///
/// - WeightedMinimumNormAllocation ("OCA"): min 1/2 S^T H S + g^T S  s.t.  E S = e, H SPD, solved
///   through its KKT system by a Cholesky factorisation of H and a rank-revealing QR of
///   L^-1 E^T (never an explicit inverse). Rank-deficient E is reported and names the equation.
/// - BoxAllocation ("OCA-box"): the same with lb <= S <= ub (actuator limits) as hard bounds,
///   solved exactly by solvers::DenseQpSolver; infeasible limits are reported with the bound.
///
/// Both take E, e, H and the bounds as matrices: assembling E from a robot model is the caller's
/// job. Every workspace is sized at construction; solve() does not allocate.

#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>

#include "octane/core/types.hpp"
#include "octane/solvers/dense_qp/dense_qp_solver.hpp"

namespace octane::formulations {

/// Outcome of an allocation.
enum class AllocationStatus {
  Success,
  RankDeficient,  ///< E has dependent rows (WeightedMinimumNormAllocation); see deficientEquation()
  Infeasible,  ///< BoxAllocation: no S meets E S = e within the bounds (or E S = e is inconsistent)
  MaxIterations,  ///< BoxAllocation: the QP's iteration cap was reached
};

std::string_view toString(AllocationStatus status);

/// Names of the entries of S and of the equations, for diagnostics only (never used on the hot
/// path). Defaults are "S[i]" and "equation i".
class AllocationNames {
 public:
  AllocationNames(Eigen::Index n, Eigen::Index m);
  /// Throws octane::Error unless names.size() == n.
  void setVariableNames(std::vector<std::string> names);
  /// Throws octane::Error unless names.size() == m.
  void setEquationNames(std::vector<std::string> names);
  const std::string& variable(Eigen::Index i) const {
    return variables_[static_cast<std::size_t>(i)];
  }
  const std::string& equation(Eigen::Index i) const {
    return equations_[static_cast<std::size_t>(i)];
  }

 private:
  std::vector<std::string> variables_;
  std::vector<std::string> equations_;
};

/// Names of the 32 entries of the paper's S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R) (eq 25), for
/// AllocationNames::setVariableNames: "Q_L N_x" .. "Q_R F_z", "M_L F_x", "M_L F_y", "M_L M_z", ..,
/// "tau_L joint 1" .. "tau_R joint 7" (joints_per_arm = 7 gives 32 entries).
std::vector<std::string> paperAllocationVariableNames(int joints_per_arm = 7);

/// Settings of WeightedMinimumNormAllocation.
struct MinimumNormSettings {
  /// A pivot of the QR of L^-1 E^T below this fraction of the largest counts as zero (E rank
  /// deficient).
  double rank_tolerance = 1e-10;
  void validate() const;
};

/// Equality-constrained weighted minimum-norm allocation (OCA, eqs 24-29), n unknowns, m equations.
class WeightedMinimumNormAllocation {
 public:
  WeightedMinimumNormAllocation(Eigen::Index n, Eigen::Index m, MinimumNormSettings settings = {});

  /// min 1/2 S^T H S s.t. E S = e. Throws octane::Error for wrong sizes, non-finite input or an H
  /// that is not symmetric positive definite. On RankDeficient, solution() solves the rank(E)
  /// most independent equations (min-norm) and residual() tells how far the others are off.
  AllocationStatus solve(const MatrixCRef& E, const VectorCRef& e, const MatrixCRef& H);
  /// The same with a linear term: min 1/2 S^T H S + g^T S s.t. E S = e.
  AllocationStatus solve(const MatrixCRef& E, const VectorCRef& e, const MatrixCRef& H,
                         const VectorCRef& g);

  AllocationStatus status() const { return status_; }
  const Vector& solution() const { return S_; }
  /// Multipliers lambda with H S + g = E^T lambda.
  const Vector& multipliers() const { return lambda_; }
  /// ||E S - e||_2 at solution().
  double residual() const { return residual_; }
  /// Numerical rank of E found by the QR (m when Success).
  Eigen::Index rank() const { return rank_; }
  /// For RankDeficient: an equation that depends on the others (-1 otherwise).
  Eigen::Index deficientEquation() const { return deficient_; }
  /// One line for logs: status, residual and, for RankDeficient, the equation's name (allocates).
  std::string describe() const;

  AllocationNames& names() { return names_; }
  const AllocationNames& names() const { return names_; }

 private:
  Eigen::Index n_;
  Eigen::Index m_;
  MinimumNormSettings settings_;
  AllocationNames names_;
  Eigen::LLT<Matrix> llt_;
  Matrix Y_;  // L^-1 E^T
  Eigen::ColPivHouseholderQR<Matrix> qr_;
  Vector h_;  // L^-1 g
  Vector c_;  // right-hand side of the projected system
  Vector w_;  // L^T S
  Vector lambda_perm_;
  Vector S_;
  Vector lambda_;
  Vector res_;
  Eigen::Matrix<double, 1, 1> householder_work_;
  AllocationStatus status_ = AllocationStatus::Success;
  double residual_ = 0.0;
  Eigen::Index rank_ = 0;
  Eigen::Index deficient_ = -1;
};

/// Bound-constrained allocation (OCA-box): min 1/2 S^T H S + g^T S s.t. E S = e, lb <= S <= ub.
class BoxAllocation {
 public:
  BoxAllocation(Eigen::Index n, Eigen::Index m, solvers::DenseQpSettings settings = {});

  /// Throws octane::Error for wrong sizes, non-finite E, e, H, NaN bounds, lb > ub, or an H not
  /// positive definite on the null space of E. Warm-starts from the previous active set.
  AllocationStatus solve(const MatrixCRef& E, const VectorCRef& e, const MatrixCRef& H,
                         const VectorCRef& lb, const VectorCRef& ub);
  AllocationStatus solve(const MatrixCRef& E, const VectorCRef& e, const MatrixCRef& H,
                         const VectorCRef& g, const VectorCRef& lb, const VectorCRef& ub);

  AllocationStatus status() const { return status_; }
  const Vector& solution() const { return qp_.solution(); }
  /// Multipliers with H S + g = E^T lambda + z (z: bound multipliers, see DenseQpSolver).
  const Vector& multipliers() const { return qp_.equalityMultipliers(); }
  const Vector& boundMultipliers() const { return qp_.boundMultipliers(); }
  const std::vector<solvers::ActiveBound>& activeBounds() const { return qp_.activeBounds(); }
  /// ||E S - e||_2 at solution().
  double residual() const { return residual_; }
  int iterations() const { return qp_.iterations(); }
  const solvers::DenseQpSolver& qp() const { return qp_; }
  solvers::DenseQpSolver& qp() { return qp_; }
  /// One line for logs: status, active bounds by name, and for Infeasible the reason with the
  /// bound or equation by name, e.g. "infeasible: no point meets the bounds and the equalities
  /// (upper bound of tau_R joint 3)" (allocates).
  std::string describe() const;

  AllocationNames& names() { return names_; }
  const AllocationNames& names() const { return names_; }

 private:
  Eigen::Index n_;
  Eigen::Index m_;
  AllocationNames names_;
  solvers::DenseQpSolver qp_;
  Vector zero_g_;
  Vector res_;
  AllocationStatus status_ = AllocationStatus::Success;
  double residual_ = 0.0;
};

}  // namespace octane::formulations
