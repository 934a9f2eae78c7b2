#include "octane/formulations/stage1/weighted_ik.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::formulations {

void WeightedIkSettings::validate(Eigen::Index n) const {
  if (W.size() != 0) {
    requireShape("WeightedIkSettings.W", W, n, n);
    requireFinite("WeightedIkSettings.W", W);
    if ((W - W.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + W.cwiseAbs().maxCoeff())) {
      throw Error("WeightedIkSettings.W: expected a symmetric matrix");
    }
    Eigen::LLT<Matrix> llt(W);
    if (llt.info() != Eigen::Success) {
      throw Error("WeightedIkSettings.W: expected a positive definite matrix");
    }
  }
  if (!(null_space_gain >= 0.0) || !std::isfinite(null_space_gain)) {
    std::ostringstream os;
    os << "WeightedIkSettings.null_space_gain: expected a finite value >= 0, got "
       << null_space_gain;
    throw Error(os.str());
  }
  requirePositive("WeightedIkSettings.singular_threshold", singular_threshold);
  requirePositive("WeightedIkSettings.max_damping", max_damping);
}

WeightedPseudoInverseIk::WeightedPseudoInverseIk(Eigen::Index n, WeightedIkSettings settings)
    : n_(n), settings_(std::move(settings)), W_llt_(n), WinvJt_(n, 6) {
  if (n < 1)
    throw Error("WeightedPseudoInverseIk: expected n >= 1 coordinates, got " + std::to_string(n));
  settings_.validate(n);
  if (settings_.W.size() == 0) settings_.W = Matrix::Identity(n, n);
  W_llt_.compute(settings_.W);
  const Matrix& W = settings_.W;
  if ((W - Matrix(W.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0) {
    W_inv_diagonal_ = W.diagonal().cwiseInverse();
  }
}

void WeightedPseudoInverseIk::factor(const JacobianCRef& J) {
  requireSize("WeightedPseudoInverseIk J columns", J.cols(), n_);
  requireFinite("WeightedPseudoInverseIk J", J);
  if (W_inv_diagonal_.size() != 0) {
    WinvJt_.noalias() = W_inv_diagonal_.asDiagonal() * J.transpose();  // diagonal W: a scaling
  } else {
    WinvJt_ = J.transpose();
    W_llt_.solveInPlace(WinvJt_);  // W^-1 J^T
  }
  U_.noalias() = J * WinvJt_;  // J W^-1 J^T (eq 23)
  const double eps = settings_.singular_threshold;
  // sigma_min >= eps exactly when U - eps^2 I is positive semi-definite: one 6 x 6 Cholesky
  // certifies the common, well-conditioned case without an eigen-decomposition.
  U_llt_.compute(U_ - (eps * eps) * Matrix6::Identity());
  if (U_llt_.info() == Eigen::Success) {
    sigma_min_ = eps;
    damping_ = 0.0;
    U_llt_.compute(U_);
    return;
  }
  eig_.compute(U_, Eigen::EigenvaluesOnly);
  sigma_min_ = std::sqrt(std::max(eig_.eigenvalues()(0), 0.0));
  const double ratio = sigma_min_ / eps;
  damping_ = ratio >= 1.0 ? 0.0 : settings_.max_damping * std::sqrt(1.0 - ratio * ratio);
  U_.diagonal().array() += damping_ * damping_;
  U_llt_.compute(U_);
}

void WeightedPseudoInverseIk::accelerations(const JacobianCRef& J, const Vector6& Jdot_qdot,
                                            const Vector6& a, const VectorCRef& qdot,
                                            VectorRef qddot) {
  requireSize("WeightedPseudoInverseIk::accelerations qdot", qdot.size(), n_);
  requireSize("WeightedPseudoInverseIk::accelerations qddot", qddot.size(), n_);
  factor(J);
  // J_W^+ (a - Jdot qdot) + k_N (I - J_W^+ J)(-qdot)
  //   = J_W^+ (a - Jdot qdot + k_N J qdot) - k_N qdot: no n x n projector is formed.
  Vector6 t = a - Jdot_qdot;
  const double kN = settings_.null_space_damping ? settings_.null_space_gain : 0.0;
  if (kN != 0.0) t.noalias() += kN * (J * qdot);
  U_llt_.solveInPlace(t);
  qddot.noalias() = WinvJt_ * t;
  if (kN != 0.0) qddot -= kN * qdot;
}

void WeightedPseudoInverseIk::velocities(const JacobianCRef& J, const Vector6& xdot,
                                         VectorRef qdot) {
  requireSize("WeightedPseudoInverseIk::velocities qdot", qdot.size(), n_);
  factor(J);
  Vector6 t = xdot;
  U_llt_.solveInPlace(t);
  qdot.noalias() = WinvJt_ * t;
}

}  // namespace octane::formulations
