#include "octane/solvers/dense_qp/dense_qp_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Jacobi>

#include "octane/core/error.hpp"

namespace octane::solvers {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

void DenseQpSettings::validate() const {
  if (max_iterations < 1) {
    throw Error("DenseQpSettings.max_iterations: expected >= 1, got " +
                std::to_string(max_iterations));
  }
  requirePositive("DenseQpSettings.bound_tolerance", bound_tolerance);
  requirePositive("DenseQpSettings.equality_tolerance", equality_tolerance);
  requirePositive("DenseQpSettings.dependency_tolerance", dependency_tolerance);
}

std::string_view toString(DenseQpStatus status) {
  switch (status) {
    case DenseQpStatus::Success:
      return "success";
    case DenseQpStatus::Infeasible:
      return "infeasible";
    case DenseQpStatus::MaxIterations:
      return "max-iterations";
  }
  return "unknown";
}

std::string_view toString(DenseQpInfeasibility reason) {
  switch (reason) {
    case DenseQpInfeasibility::None:
      return "none";
    case DenseQpInfeasibility::InconsistentEqualities:
      return "inconsistent equalities";
    case DenseQpInfeasibility::BoundsAndEqualities:
      return "no point meets the bounds and the equalities";
  }
  return "unknown";
}

DenseQpSolver::DenseQpSolver(Eigen::Index n, Eigen::Index m_eq, DenseQpSettings settings)
    : DenseQpSolver(n, m_eq, 0, settings) {}

DenseQpSolver::DenseQpSolver(Eigen::Index n, Eigen::Index m_eq, Eigen::Index m_in,
                             DenseQpSettings settings)
    : n_(n), m_(m_eq), m_in_(m_in), settings_(settings) {
  if (m_in < 0) {
    throw Error("DenseQpSolver: number of inequality rows m_in must be >= 0, got " +
                std::to_string(m_in));
  }
  C_ = Matrix::Zero(m_in, n);
  c_lo_ = Vector::Constant(m_in, -kInf);
  c_hi_ = Vector::Constant(m_in, kInf);
  w_rows_ = Vector::Zero(m_in);
  if (n < 1)
    throw Error("DenseQpSolver: number of variables n must be >= 1, got " + std::to_string(n));
  if (m_eq < 0 || m_eq > n) {
    throw Error("DenseQpSolver: number of equalities m_eq must be in [0, n = " + std::to_string(n) +
                "], got " + std::to_string(m_eq));
  }
  settings_.validate();
  G_.resize(n, n);
  a_.resize(n);
  // Sized and with a defined status: LLT(n) alone leaves its status unset, and copying or
  // assigning it reads that indeterminate value (undefined behaviour).
  llt_.compute(Matrix::Identity(n, n));
  J_.resize(n, n);
  R_.resize(n, n);
  d_.resize(n);
  z_.resize(n);
  r_.resize(n);
  u_.resize(n);
  u_trial_.resize(n);
  x_ = Vector::Zero(n);
  Jta_.resize(n);
  y_work_.resize(n);
  b_active_.resize(n);
  y_eq_ = Vector::Zero(m_eq);
  z_bound_ = Vector::Zero(n);
  AtA_.resize(n, n);
  active_.reserve(static_cast<std::size_t>(n + 1));
  dependent_eq_.reserve(static_cast<std::size_t>(m_eq));
  previous_.reserve(static_cast<std::size_t>(n + 1));
  active_bounds_.reserve(static_cast<std::size_t>(n));
}

void DenseQpSolver::resetWarmStart() { previous_.clear(); }

void DenseQpSolver::checkInputs(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                                const VectorCRef& b_eq, const VectorCRef& lb,
                                const VectorCRef& ub) const {
  requireShape("DenseQpSolver::solve H", H, n_, n_);
  requireSize("DenseQpSolver::solve g", g.size(), n_);
  requireShape("DenseQpSolver::solve A_eq", A_eq, m_, n_);
  requireSize("DenseQpSolver::solve b_eq", b_eq.size(), m_);
  requireSize("DenseQpSolver::solve lb", lb.size(), n_);
  requireSize("DenseQpSolver::solve ub", ub.size(), n_);
  requireFinite("DenseQpSolver::solve H", H);
  requireFinite("DenseQpSolver::solve g", g);
  requireFinite("DenseQpSolver::solve A_eq", A_eq);
  requireFinite("DenseQpSolver::solve b_eq", b_eq);
  for (Eigen::Index i = 0; i < n_; ++i) {
    if (std::isnan(lb(i)) || std::isnan(ub(i)) || lb(i) > ub(i) || lb(i) == kInf ||
        ub(i) == -kInf) {
      std::ostringstream os;
      os << "DenseQpSolver::solve bounds of entry " << i << ": expected lb <= ub with lb < +inf "
         << "and ub > -inf, got lb = " << lb(i) << ", ub = " << ub(i);
      throw Error(os.str());
    }
  }
}

void DenseQpSolver::factorHessian(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                                  const VectorCRef& b_eq) {
  // The dual method needs a positive definite Hessian. When H is positive definite only on the
  // null space of A_eq, H + rho A^T A is positive definite for rho large enough and, with the
  // linear term shifted by -rho A^T b, equals the original objective plus a constant on the
  // feasible set, so the solution is unchanged.
  auto acceptable = [this]() {
    if (llt_.info() != Eigen::Success) return false;
    const auto diag = llt_.matrixLLT().diagonal();
    const double lo = diag.minCoeff();
    const double hi = diag.maxCoeff();
    return lo > 0.0 && lo * lo > 1e-13 * hi * hi;
  };
  G_ = H;
  a_ = g;
  llt_.compute(G_);
  if (!acceptable()) {
    bool ok = false;
    if (m_ > 0) {
      AtA_.noalias() = A_eq.transpose() * A_eq;
      const double scale_h = std::max(H.diagonal().cwiseAbs().maxCoeff(), 1e-12);
      const double scale_a = std::max(AtA_.diagonal().maxCoeff(), 1e-300);
      double rho = scale_h / scale_a;
      for (int attempt = 0; attempt < 8 && !ok; ++attempt, rho *= 10.0) {
        G_ = H;
        G_ += rho * AtA_;
        llt_.compute(G_);
        if (acceptable()) {
          a_ = g;
          a_.noalias() -= (rho * A_eq.transpose()) * b_eq;
          ok = true;
        }
      }
    }
    if (!ok) {
      throw Error(
          "DenseQpSolver::solve H: expected a matrix positive definite on the null space of A_eq "
          "(its Cholesky factorisation failed, also after adding rho A_eq^T A_eq)");
    }
  }
  J_.setIdentity();
  llt_.matrixU().solveInPlace(J_);  // J = L^-T (Q = I with no active constraint)
  q_ = 0;
  active_.clear();
}

void DenseQpSolver::normalTimesJ(Eigen::Index id, const MatrixCRef& A_eq) {
  if (id < m_) {
    d_.noalias() = J_.transpose() * A_eq.row(id).transpose();
  } else if (id < m_ + n_) {
    d_ = J_.row(id - m_).transpose();
  } else if (id < m_ + 2 * n_) {
    d_ = -J_.row(id - m_ - n_).transpose();
  } else if (id < m_ + 2 * n_ + m_in_) {
    d_.noalias() = J_.transpose() * C_.row(id - m_ - 2 * n_).transpose();
  } else {
    d_.noalias() = J_.transpose() * C_.row(id - m_ - 2 * n_ - m_in_).transpose();
    d_ = -d_;
  }
}

double DenseQpSolver::rowSlack(Eigen::Index id) const {
  const Eigen::Index r = id - m_ - 2 * n_;
  if (r < m_in_) return C_.row(r).dot(x_) - c_lo_(r);
  return c_hi_(r - m_in_) - C_.row(r - m_in_).dot(x_);
}

double DenseQpSolver::constraintValue(Eigen::Index id, const MatrixCRef& A_eq,
                                      const VectorCRef& b_eq, const VectorCRef& lb,
                                      const VectorCRef& ub) const {
  if (id < m_) return A_eq.row(id).dot(x_) - b_eq(id);
  if (id < m_ + n_) return x_(id - m_) - lb(id - m_);
  if (id < m_ + 2 * n_) return ub(id - m_ - n_) - x_(id - m_ - n_);
  return rowSlack(id);
}

bool DenseQpSolver::addConstraint(Eigen::Index id) {
  const double norm_all = d_.norm();
  // Rotate the part of d outside the active span into its first entry (columns of J change
  // accordingly, J^T N = [R; 0] is kept).
  for (Eigen::Index j = n_ - 1; j > q_; --j) {
    Eigen::JacobiRotation<double> rot;
    rot.makeGivens(d_(j - 1), d_(j));
    d_.applyOnTheLeft(j - 1, j, rot.adjoint());
    d_(j) = 0.0;
    J_.applyOnTheRight(j - 1, j, rot);
  }
  if (q_ >= n_ || std::abs(d_(q_)) <= settings_.dependency_tolerance * norm_all) return false;
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_.push_back(id);
  ++q_;
  return true;
}

void DenseQpSolver::dropConstraint(Eigen::Index k) {
  for (Eigen::Index j = k + 1; j < q_; ++j) {
    R_.col(j - 1).head(q_) = R_.col(j).head(q_);
    u_(j - 1) = u_(j);
  }
  // R is now upper Hessenberg in columns k..q-2: restore the triangle by rotations of rows.
  for (Eigen::Index j = k; j + 1 < q_; ++j) {
    Eigen::JacobiRotation<double> rot;
    rot.makeGivens(R_(j, j), R_(j + 1, j));
    R_.block(j, j, 2, q_ - 1 - j).applyOnTheLeft(0, 1, rot.adjoint());
    R_(j + 1, j) = 0.0;
    J_.applyOnTheRight(j, j + 1, rot);
  }
  active_.erase(active_.begin() + k);
  --q_;
}

void DenseQpSolver::activeRhs(const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub) {
  for (Eigen::Index j = 0; j < q_; ++j) {
    const Eigen::Index id = active_[static_cast<std::size_t>(j)];
    if (id < m_) {
      b_active_(j) = b_eq(id);
    } else if (id < m_ + n_) {
      b_active_(j) = lb(id - m_);
    } else if (id < m_ + 2 * n_) {
      b_active_(j) = -ub(id - m_ - n_);
    } else if (id < m_ + 2 * n_ + m_in_) {
      b_active_(j) = c_lo_(id - m_ - 2 * n_);
    } else {
      b_active_(j) = -c_hi_(id - m_ - 2 * n_ - m_in_);
    }
  }
}

void DenseQpSolver::manifoldMinimiser(const VectorCRef& b_active) {
  // With x = J y the objective is 1/2 |y|^2 + (J^T a)^T y and the active constraints read
  // R^T y_1 = b_A, so y_1 = R^-T b_A, y_2 = -(J^T a)_2 and u = R^-1 (y_1 + (J^T a)_1).
  Jta_.noalias() = J_.transpose() * a_;
  const Eigen::Index q = q_;
  y_work_.head(q) = b_active.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(y_work_.head(q));
  y_work_.tail(n_ - q) = -Jta_.tail(n_ - q);
  x_.noalias() = J_ * y_work_;
  u_.head(q) = y_work_.head(q) + Jta_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
}

DenseQpStatus DenseQpSolver::solve(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                                   const VectorCRef& b_eq, const VectorCRef& lb,
                                   const VectorCRef& ub) {
  c_lo_.setConstant(-kInf);
  c_hi_.setConstant(kInf);
  return solveCore(H, g, A_eq, b_eq, lb, ub);
}

DenseQpStatus DenseQpSolver::solve(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                                   const VectorCRef& b_eq, const VectorCRef& lb,
                                   const VectorCRef& ub, const MatrixCRef& C,
                                   const VectorCRef& c_lo, const VectorCRef& c_hi) {
  requireShape("DenseQpSolver::solve C", C, m_in_, n_);
  requireSize("DenseQpSolver::solve c_lo", c_lo.size(), m_in_);
  requireSize("DenseQpSolver::solve c_hi", c_hi.size(), m_in_);
  requireFinite("DenseQpSolver::solve C", C);
  for (Eigen::Index r = 0; r < m_in_; ++r) {
    if (std::isnan(c_lo(r)) || std::isnan(c_hi(r)) || c_lo(r) > c_hi(r) || c_lo(r) == kInf ||
        c_hi(r) == -kInf) {
      std::ostringstream os;
      os << "DenseQpSolver::solve row " << r << ": expected c_lo <= c_hi with c_lo < +inf and "
         << "c_hi > -inf, got c_lo = " << c_lo(r) << ", c_hi = " << c_hi(r);
      throw Error(os.str());
    }
  }
  C_ = C;
  c_lo_ = c_lo;
  c_hi_ = c_hi;
  return solveCore(H, g, A_eq, b_eq, lb, ub);
}

DenseQpStatus DenseQpSolver::solveCore(const MatrixCRef& H, const VectorCRef& g,
                                       const MatrixCRef& A_eq, const VectorCRef& b_eq,
                                       const VectorCRef& lb, const VectorCRef& ub) {
  checkInputs(H, g, A_eq, b_eq, lb, ub);
  factorHessian(H, g, A_eq, b_eq);
  status_ = DenseQpStatus::Success;
  reason_ = DenseQpInfeasibility::None;
  infeasible_index_ = -1;
  infeasible_row_ = -1;
  iterations_ = 0;
  dependent_eq_.clear();

  // Equalities enter the working set first and never leave it.
  for (Eigen::Index i = 0; i < m_; ++i) {
    normalTimesJ(i, A_eq);
    if (!addConstraint(i)) dependent_eq_.push_back(i);
  }
  const Eigen::Index q_eq = q_;
  if (settings_.warm_start) {
    for (const Eigen::Index id : previous_) {
      double bound = 0.0;
      if (id < m_ + 2 * n_) {
        const Eigen::Index var = id < m_ + n_ ? id - m_ : id - m_ - n_;
        bound = id < m_ + n_ ? lb(var) : ub(var);
      } else {
        const Eigen::Index r = id - m_ - 2 * n_;
        bound = r < m_in_ ? c_lo_(r) : c_hi_(r - m_in_);
      }
      if (!std::isfinite(bound)) continue;
      normalTimesJ(id, A_eq);
      if (addConstraint(id)) ++iterations_;
    }
  }
  activeRhs(b_eq, lb, ub);
  manifoldMinimiser(b_active_);
  for (const Eigen::Index i : dependent_eq_) {
    const double res = A_eq.row(i).dot(x_) - b_eq(i);
    if (std::abs(res) > settings_.equality_tolerance * std::max(1.0, std::abs(b_eq(i)))) {
      status_ = DenseQpStatus::Infeasible;
      reason_ = DenseQpInfeasibility::InconsistentEqualities;
      infeasible_index_ = i;
      finish(H, g, A_eq, b_eq, lb, ub);
      return status_;
    }
  }
  // A warm-start bound with a negative multiplier does not belong to the active set: release the
  // most negative one and re-minimise until the state is dual feasible, as the dual method needs.
  while (q_ > q_eq) {
    Eigen::Index worst = -1;
    double worst_u = 0.0;
    for (Eigen::Index j = q_eq; j < q_; ++j) {
      if (u_(j) < worst_u) {
        worst_u = u_(j);
        worst = j;
      }
    }
    if (worst < 0) break;
    dropConstraint(worst);
    ++iterations_;
    activeRhs(b_eq, lb, ub);
    manifoldMinimiser(b_active_);
  }

  auto isActive = [this](Eigen::Index id) {
    return std::find(active_.begin(), active_.end(), id) != active_.end();
  };

  while (true) {
    // Most violated bound.
    Eigen::Index p = -1;
    double s_p = -settings_.bound_tolerance;
    for (Eigen::Index i = 0; i < n_; ++i) {
      const double s_lo = x_(i) - lb(i);
      const double s_up = ub(i) - x_(i);
      if (s_lo < s_p && !isActive(m_ + i)) {
        s_p = s_lo;
        p = m_ + i;
      }
      if (s_up < s_p && !isActive(m_ + n_ + i)) {
        s_p = s_up;
        p = m_ + n_ + i;
      }
    }
    for (Eigen::Index r = 0; r < m_in_; ++r) {
      const double v = C_.row(r).dot(x_);
      const double s_lo = v - c_lo_(r);
      const double s_up = c_hi_(r) - v;
      if (s_lo < s_p && !isActive(m_ + 2 * n_ + r)) {
        s_p = s_lo;
        p = m_ + 2 * n_ + r;
      }
      if (s_up < s_p && !isActive(m_ + 2 * n_ + m_in_ + r)) {
        s_p = s_up;
        p = m_ + 2 * n_ + m_in_ + r;
      }
    }
    if (p < 0) break;

    double u_p = 0.0;
    bool added = false;
    while (!added) {
      if (iterations_ >= settings_.max_iterations) {
        status_ = DenseQpStatus::MaxIterations;
        finish(H, g, A_eq, b_eq, lb, ub);
        return status_;
      }
      normalTimesJ(p, A_eq);
      const Eigen::Index q = q_;
      const double d2_sq = d_.tail(n_ - q).squaredNorm();
      const bool has_primal_step = std::sqrt(d2_sq) > settings_.dependency_tolerance * d_.norm();
      r_.head(q) = d_.head(q);
      R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
      // Largest dual step before an active bound's multiplier reaches zero.
      double t1 = kInf;
      Eigen::Index k = -1;
      for (Eigen::Index j = 0; j < q; ++j) {
        if (active_[static_cast<std::size_t>(j)] >= m_ && r_(j) > 0.0) {
          const double t = u_(j) / r_(j);
          if (t < t1) {
            t1 = t;
            k = j;
          }
        }
      }
      const double t2 = has_primal_step ? -s_p / d2_sq : kInf;
      if (t1 == kInf && t2 == kInf) {
        // n_p is a non-positive combination of the active normals: a certificate that the
        // bound p cannot hold together with the active constraints.
        status_ = DenseQpStatus::Infeasible;
        reason_ = DenseQpInfeasibility::BoundsAndEqualities;
        if (p < m_ + 2 * n_) {
          infeasible_index_ = p < m_ + n_ ? p - m_ : p - m_ - n_;
          infeasible_side_ = p < m_ + n_ ? BoundSide::Lower : BoundSide::Upper;
        } else {
          const Eigen::Index r = p - m_ - 2 * n_;
          infeasible_row_ = r < m_in_ ? r : r - m_in_;
          infeasible_side_ = r < m_in_ ? BoundSide::Lower : BoundSide::Upper;
        }
        finish(H, g, A_eq, b_eq, lb, ub);
        return status_;
      }
      const double t = std::min(t1, t2);
      u_.head(q) -= t * r_.head(q);
      u_p += t;
      if (t2 < kInf) {
        z_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
        x_ += t * z_;
        s_p += t * d2_sq;
      }
      ++iterations_;
      if (t2 <= t1) {
        addConstraint(p);  // d_ is J^T n_p for the current J
        u_(q_ - 1) = u_p;
        added = true;
      } else {
        dropConstraint(k);
      }
    }
  }
  // Recompute the solution on the final active set so it is exact, not accumulated by steps.
  activeRhs(b_eq, lb, ub);
  manifoldMinimiser(b_active_);
  previous_.clear();
  for (Eigen::Index j = q_eq; j < q_; ++j)
    previous_.push_back(active_[static_cast<std::size_t>(j)]);
  finish(H, g, A_eq, b_eq, lb, ub);
  return status_;
}

void DenseQpSolver::finish(const MatrixCRef& H, const VectorCRef& g, const MatrixCRef& A_eq,
                           const VectorCRef& b_eq, const VectorCRef& lb, const VectorCRef& ub) {
  y_eq_.setZero();
  z_bound_.setZero();
  w_rows_.setZero();
  active_rows_ = 0;
  active_bounds_.clear();
  for (Eigen::Index j = 0; j < q_; ++j) {
    const Eigen::Index id = active_[static_cast<std::size_t>(j)];
    if (id < m_) {
      y_eq_(id) = u_(j);
    } else if (id < m_ + n_) {
      z_bound_(id - m_) = u_(j);
      active_bounds_.push_back({id - m_, BoundSide::Lower});
    } else if (id < m_ + 2 * n_) {
      z_bound_(id - m_ - n_) = -u_(j);
      active_bounds_.push_back({id - m_ - n_, BoundSide::Upper});
    } else if (id < m_ + 2 * n_ + m_in_) {
      w_rows_(id - m_ - 2 * n_) = u_(j);
      ++active_rows_;
    } else {
      w_rows_(id - m_ - 2 * n_ - m_in_) = -u_(j);
      ++active_rows_;
    }
  }
  y_work_.noalias() = H * x_;
  objective_ = 0.5 * x_.dot(y_work_) + g.dot(x_);
  eq_residual_ = 0.0;
  for (Eigen::Index i = 0; i < m_; ++i) {
    eq_residual_ = std::max(eq_residual_, std::abs(A_eq.row(i).dot(x_) - b_eq(i)));
  }
  bound_violation_ = 0.0;
  for (Eigen::Index i = 0; i < n_; ++i) {
    bound_violation_ = std::max({bound_violation_, lb(i) - x_(i), x_(i) - ub(i)});
  }
  for (Eigen::Index r = 0; r < m_in_; ++r) {
    const double v = C_.row(r).dot(x_);
    bound_violation_ = std::max({bound_violation_, c_lo_(r) - v, v - c_hi_(r)});
  }
}

}  // namespace octane::solvers
