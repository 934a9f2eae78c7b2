#include "octane/formulations/allocation/allocation.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::formulations {

std::string_view toString(AllocationStatus status) {
  switch (status) {
    case AllocationStatus::Success:
      return "success";
    case AllocationStatus::RankDeficient:
      return "rank-deficient";
    case AllocationStatus::Infeasible:
      return "infeasible";
    case AllocationStatus::MaxIterations:
      return "max-iterations";
  }
  return "unknown";
}

AllocationNames::AllocationNames(Eigen::Index n, Eigen::Index m) {
  variables_.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) variables_.push_back("S[" + std::to_string(i) + "]");
  equations_.reserve(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < m; ++i) equations_.push_back("equation " + std::to_string(i));
}

void AllocationNames::setVariableNames(std::vector<std::string> names) {
  requireSize("AllocationNames::setVariableNames names", static_cast<Eigen::Index>(names.size()),
              static_cast<Eigen::Index>(variables_.size()));
  variables_ = std::move(names);
}

void AllocationNames::setEquationNames(std::vector<std::string> names) {
  requireSize("AllocationNames::setEquationNames names", static_cast<Eigen::Index>(names.size()),
              static_cast<Eigen::Index>(equations_.size()));
  equations_ = std::move(names);
}

std::vector<std::string> paperAllocationVariableNames(int joints_per_arm) {
  if (joints_per_arm < 1) {
    throw Error("paperAllocationVariableNames joints_per_arm: expected >= 1, got " +
                std::to_string(joints_per_arm));
  }
  std::vector<std::string> names;
  for (const char* arm : {"L", "R"}) {
    for (const char* c : {"N_x", "N_y", "N_z", "F_x", "F_y", "F_z"}) {
      names.push_back(std::string("Q_") + arm + " " + c);
    }
  }
  for (const char* arm : {"L", "R"}) {
    for (const char* c : {"F_x", "F_y", "M_z"}) names.push_back(std::string("M_") + arm + " " + c);
  }
  for (const char* arm : {"L", "R"}) {
    for (int j = 1; j <= joints_per_arm; ++j) {
      names.push_back(std::string("tau_") + arm + " joint " + std::to_string(j));
    }
  }
  return names;
}

void MinimumNormSettings::validate() const {
  requirePositive("MinimumNormSettings.rank_tolerance", rank_tolerance);
}

namespace {
void checkDims(std::string_view who, Eigen::Index n, Eigen::Index m) {
  if (n < 1 || m < 0 || m > n) {
    std::ostringstream os;
    os << who << ": expected n >= 1 unknowns and 0 <= m <= n equations, got n = " << n
       << ", m = " << m;
    throw Error(os.str());
  }
}
}  // namespace

WeightedMinimumNormAllocation::WeightedMinimumNormAllocation(Eigen::Index n, Eigen::Index m,
                                                             MinimumNormSettings settings)
    : n_(n),
      m_(m),
      settings_(settings),
      names_((checkDims("WeightedMinimumNormAllocation", n, m), n), m),
      llt_(n),
      Y_(n, m),
      qr_(n, m),
      h_(n),
      c_(m),
      w_(n),
      lambda_perm_(m),
      S_(Vector::Zero(n)),
      lambda_(Vector::Zero(m)),
      res_(m) {
  settings_.validate();
  // A defined status from the start: LLT(n) leaves it unset, and copying the object would read
  // that indeterminate value (undefined behaviour).
  llt_.compute(Matrix::Identity(n, n));
  qr_.setThreshold(settings_.rank_tolerance);
}

AllocationStatus WeightedMinimumNormAllocation::solve(const MatrixCRef& E, const VectorCRef& e,
                                                      const MatrixCRef& H) {
  h_.setZero();  // g = 0
  return solve(E, e, H, h_);
}

AllocationStatus WeightedMinimumNormAllocation::solve(const MatrixCRef& E, const VectorCRef& e,
                                                      const MatrixCRef& H, const VectorCRef& g) {
  requireShape("WeightedMinimumNormAllocation::solve E", E, m_, n_);
  requireSize("WeightedMinimumNormAllocation::solve e", e.size(), m_);
  requireShape("WeightedMinimumNormAllocation::solve H", H, n_, n_);
  requireSize("WeightedMinimumNormAllocation::solve g", g.size(), n_);
  requireFinite("WeightedMinimumNormAllocation::solve E", E);
  requireFinite("WeightedMinimumNormAllocation::solve e", e);
  requireFinite("WeightedMinimumNormAllocation::solve H", H);
  requireFinite("WeightedMinimumNormAllocation::solve g", g);

  // H = L L^T. With w = L^T S the problem is min 1/2 |w|^2 + h^T w s.t. Y^T w = e, Y = L^-1 E^T,
  // h = L^-1 g; Y P = Q R (column-pivoted QR, rank revealing) gives w = -h + Q [z; 0] with
  // R^T z = P^T (e + Y^T h), and lambda = P R^-1 z.
  llt_.compute(H);
  if (llt_.info() != Eigen::Success || !(llt_.matrixLLT().diagonal().minCoeff() > 0.0)) {
    throw Error(
        "WeightedMinimumNormAllocation::solve H: expected a symmetric positive definite "
        "matrix (its Cholesky factorisation failed)");
  }
  h_ = g;  // g may alias h_ (the overload without g passes h_ = 0)
  llt_.matrixL().solveInPlace(h_);
  Y_ = E.transpose();
  llt_.matrixL().solveInPlace(Y_);
  qr_.compute(Y_);
  rank_ = qr_.rank();
  const auto& perm = qr_.colsPermutation().indices();
  deficient_ = rank_ < m_ ? perm(rank_) : -1;
  status_ = rank_ < m_ ? AllocationStatus::RankDeficient : AllocationStatus::Success;

  res_.noalias() = Y_.transpose() * h_;
  res_ += e;
  for (Eigen::Index j = 0; j < m_; ++j) c_(j) = res_(perm(j));
  const Eigen::Index r = rank_;
  const auto R11 = qr_.matrixQR().topLeftCorner(r, r).triangularView<Eigen::Upper>();
  R11.transpose().solveInPlace(c_.head(r));
  w_.setZero();
  w_.head(r) = c_.head(r);
  // w = Q [z; 0], applying the reflectors one by one (Eigen's HouseholderSequence product
  // allocates a temporary per reflector).
  for (Eigen::Index k = m_ - 1; k >= 0; --k) {
    w_.tail(n_ - k).applyHouseholderOnTheLeft(qr_.matrixQR().col(k).tail(n_ - k - 1),
                                              qr_.hCoeffs()(k), householder_work_.data());
  }
  w_ -= h_;
  S_ = w_;
  llt_.matrixU().solveInPlace(S_);

  lambda_perm_.head(r) = c_.head(r);
  R11.solveInPlace(lambda_perm_.head(r));
  lambda_.setZero();
  for (Eigen::Index j = 0; j < r; ++j) lambda_(perm(j)) = lambda_perm_(j);

  res_.noalias() = E * S_;
  res_ -= e;
  residual_ = res_.norm();
  return status_;
}

std::string WeightedMinimumNormAllocation::describe() const {
  std::ostringstream os;
  os << toString(status_) << ", |E S - e| = " << residual_;
  if (status_ == AllocationStatus::RankDeficient) {
    os << ", E has rank " << rank_ << " < " << m_ << ": equation '" << names_.equation(deficient_)
       << "' depends on the others";
  }
  return os.str();
}

BoxAllocation::BoxAllocation(Eigen::Index n, Eigen::Index m, solvers::DenseQpSettings settings)
    : n_(n),
      m_(m),
      names_((checkDims("BoxAllocation", n, m), n), m),
      qp_(n, m, settings),
      zero_g_(Vector::Zero(n)),
      res_(m) {}

AllocationStatus BoxAllocation::solve(const MatrixCRef& E, const VectorCRef& e, const MatrixCRef& H,
                                      const VectorCRef& lb, const VectorCRef& ub) {
  return solve(E, e, H, zero_g_, lb, ub);
}

AllocationStatus BoxAllocation::solve(const MatrixCRef& E, const VectorCRef& e, const MatrixCRef& H,
                                      const VectorCRef& g, const VectorCRef& lb,
                                      const VectorCRef& ub) {
  switch (qp_.solve(H, g, E, e, lb, ub)) {
    case solvers::DenseQpStatus::Success:
      status_ = AllocationStatus::Success;
      break;
    case solvers::DenseQpStatus::Infeasible:
      status_ = AllocationStatus::Infeasible;
      break;
    case solvers::DenseQpStatus::MaxIterations:
      status_ = AllocationStatus::MaxIterations;
      break;
  }
  res_.noalias() = E * qp_.solution();
  res_ -= e;
  residual_ = res_.norm();
  return status_;
}

std::string BoxAllocation::describe() const {
  std::ostringstream os;
  os << toString(status_);
  if (status_ == AllocationStatus::Infeasible) {
    os << ": " << solvers::toString(qp_.infeasibleReason());
    if (qp_.infeasibleReason() == solvers::DenseQpInfeasibility::InconsistentEqualities) {
      os << " (equation '" << names_.equation(qp_.infeasibleIndex()) << "')";
    } else {
      os << " (" << (qp_.infeasibleSide() == solvers::BoundSide::Lower ? "lower" : "upper")
         << " bound of '" << names_.variable(qp_.infeasibleIndex()) << "')";
    }
    return os.str();
  }
  os << ", |E S - e| = " << residual_ << ", " << qp_.iterations() << " iterations";
  if (!qp_.activeBounds().empty()) {
    os << ", active bounds:";
    for (const auto& b : qp_.activeBounds()) {
      os << " '" << names_.variable(b.index) << "' "
         << (b.side == solvers::BoundSide::Lower ? "lower" : "upper");
    }
  }
  return os.str();
}

}  // namespace octane::formulations
