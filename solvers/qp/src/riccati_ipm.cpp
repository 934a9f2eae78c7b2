#include "octane/solvers/qp/riccati_ipm.hpp"

#include <cmath>

#include "octane/solvers/blas/dense_kernels.hpp"

namespace octane::solvers {
namespace {

std::size_t idx(int k) { return static_cast<std::size_t>(k); }

}  // namespace

RiccatiNewtonSolver::RiccatiNewtonSolver(const LtvQpDimensions& dims) : d_(dims) {
  d_.validate();
  const int N = d_.N, nx = d_.nx, nu = d_.nu, ne = d_.ne;
  P_.assign(idx(N) + 1, Matrix::Zero(nx, nx));
  K_.assign(idx(N), Matrix::Zero(nu, nx));
  if (ne > 0) {
    Knu_.assign(idx(N), Matrix::Zero(ne, nx));
    UX_.assign(idx(N), Matrix::Zero(nu, nx));
    // Factorising an identity once sizes every factor's storage (no allocation in solves).
    lu_ = std::vector<Eigen::PartialPivLU<Matrix>>(idx(N));
    for (auto& lu : lu_) lu.compute(Matrix::Identity(nu + ne, nu + ne));
    kkt_ = Matrix::Zero(nu + ne, nu + ne);
    kkt_rhs_ = Matrix::Zero(nu + ne, nx);
    kkt_sol_ = Matrix::Zero(nu + ne, nx);
    rhs_e_ = Vector::Zero(nu + ne);
    sol_e_ = Vector::Zero(nu + ne);
  } else {
    llt_ = std::vector<Eigen::LLT<Matrix>>(idx(N));
    for (auto& llt : llt_) llt.compute(Matrix::Identity(nu, nu));
    factor_W_.assign(idx(N), Matrix::Identity(nu + nx, nu + nx));
    factor_N_ = Matrix::Identity(nx, nx);
    M_ = Matrix::Zero(nx, nu + nx);
    l_ = Matrix::Zero(nu, N);
  }
  PA_ = Matrix::Zero(nx, nx);
  PB_ = Matrix::Zero(nx, nu);
  Hxx_ = Matrix::Zero(nx, nx);
  Hux_ = Matrix::Zero(nu, nx);
  Huu_ = Matrix::Zero(nu, nu);
  p_ = Matrix::Zero(nx, N + 1);
  k_ = Matrix::Zero(nu, N);
  knu_ = Matrix::Zero(ne, N);
  tx_ = Vector::Zero(nx);
  hx_ = Vector::Zero(nx);
  hu_ = Vector::Zero(nu);
  tu_ = Vector::Zero(nu);
}

double RiccatiNewtonSolver::factorFlops(const LtvQpDimensions& d) {
  const double nx = d.nx, nu = d.nu;
  if (d.ne == 0) {
    // Per stage: L^T [B A] (triangular times dense): nx^2 (nx + nu); the symmetric rank update
    // with (L^T [B A])^T: (nx + nu)^2 nx; Cholesky of the (nx + nu) stage matrix: (nx + nu)^3 / 3.
    const double n = nx + nu;
    return d.N * (nx * nx * n + n * n * nx + n * n * n / 3) + nx * nx * nx / 3;
  }
  // Per stage: P A and A^T (P A): 4 nx^3; P B, B^T (P A) and the update Hux^T K: 6 nx^2 nu;
  // B^T (P B) and the two triangular solves for K: 4 nx nu^2; Cholesky of Huu: nu^3 / 3.
  const double per_stage =
      4 * nx * nx * nx + 6 * nx * nx * nu + 4 * nx * nu * nu + nu * nu * nu / 3;
  return d.N * per_stage;
}

Eigen::Block<const Matrix> RiccatiNewtonSolver::factorOfP(int k) const {
  const Matrix& F = k == d_.N ? factor_N_ : factor_W_[idx(k)];
  return F.bottomRightCorner(d_.nx, d_.nx);
}

bool RiccatiNewtonSolver::factor(const LtvQp& qp, const NewtonSystem& sys) {
  square_root_ = d_.ne == 0 && factorSquareRoot(qp, sys, nullptr);
  return square_root_ || factorClassic(qp, sys);
}

bool RiccatiNewtonSolver::factorAndSolve(const LtvQp& qp, const NewtonSystem& sys,
                                         NewtonStep& step) {
  square_root_ = d_.ne == 0 && factorSquareRoot(qp, sys, &step);
  if (square_root_) return forwardSquareRoot(qp, sys, step);
  return factorClassic(qp, sys) && solveClassic(qp, sys, step);
}

bool RiccatiNewtonSolver::solve(const LtvQp& qp, const NewtonSystem& sys, NewtonStep& step) {
  return square_root_ ? solveSquareRoot(qp, sys, step) : solveClassic(qp, sys, step);
}

bool RiccatiNewtonSolver::factorSquareRoot(const LtvQp& qp, const NewtonSystem& sys,
                                           NewtonStep* step) {
  const int N = d_.N, nx = d_.nx, nu = d_.nu;
  factor_N_.triangularView<Eigen::Lower>() = sys.Hxx[idx(N)];
  factor_N_.diagonal() += sys.dxx.col(N);
  if (blas::choleskyLower(factor_N_) != 0) return false;
  if (step != nullptr) p_.col(N) = sys.gx.col(N);
  for (int k = N - 1; k >= 0; --k) {
    const LtvQpStage& s = qp.stage(k);
    // L = Cholesky factor of P_{k+1}; M = L^T [B A].
    M_.leftCols(nu) = s.B;
    M_.rightCols(nx) = s.A;
    blas::lowerTransposedTimes(factorOfP(k + 1), M_);
    // Lower triangle of [Huu Hux; Hux^T Hxx] + M^T M, factored in place.
    Matrix& W = factor_W_[idx(k)];
    W.topLeftCorner(nu, nu).template triangularView<Eigen::Lower>() = sys.Huu[idx(k)];
    W.topLeftCorner(nu, nu).diagonal() += sys.duu.col(k);
    W.bottomLeftCorner(nx, nu) = sys.Hux[idx(k)].transpose();
    W.bottomRightCorner(nx, nx).template triangularView<Eigen::Lower>() = sys.Hxx[idx(k)];
    W.bottomRightCorner(nx, nx).diagonal() += sys.dxx.col(k);
    blas::addTransposedSquareLower(M_, W);
    const int info = blas::choleskyLower(W);
    // At k = 0 only the Huu block matters (dx_0 = 0): a singular P_0 is harmless once the first
    // nu columns are factored.
    if (info != 0) {
      if (k > 0 || info <= nu) return false;
      for (int j = 0; j < nu; ++j) {
        if (!W.col(j).segment(j, nu - j).allFinite()) return false;
      }
    }
    if (step != nullptr) backwardSquareRoot(qp, sys, k);
  }
  return true;
}

bool RiccatiNewtonSolver::solveSquareRoot(const LtvQp& qp, const NewtonSystem& sys,
                                          NewtonStep& step) {
  p_.col(d_.N) = sys.gx.col(d_.N);
  for (int k = d_.N - 1; k >= 0; --k) backwardSquareRoot(qp, sys, k);
  return forwardSquareRoot(qp, sys, step);
}

// Stage k of the backward pass: p_k and l_k from p_{k+1} and the factors of stages k and k+1.
void RiccatiNewtonSolver::backwardSquareRoot(const LtvQp& qp, const NewtonSystem& sys, int k) {
  const int nx = d_.nx, nu = d_.nu;
  const LtvQpStage& s = qp.stage(k);
  const auto L = factorOfP(k + 1).triangularView<Eigen::Lower>();
  // tx = P_{k+1} c_k + p_{k+1} = L (L^T c) + p
  hx_.noalias() = L.transpose() * sys.c.col(k);
  tx_ = p_.col(k + 1);
  tx_.noalias() += L * hx_;
  hx_ = sys.gx.col(k);
  hx_.noalias() += s.A.transpose() * tx_;
  hu_ = sys.gu.col(k);
  hu_.noalias() += s.B.transpose() * tx_;
  const Matrix& W = factor_W_[idx(k)];
  tu_ = hu_;
  W.topLeftCorner(nu, nu).template triangularView<Eigen::Lower>().solveInPlace(tu_);
  l_.col(k) = tu_;
  // p_k = hx - Lxu Luu^-1 hu
  auto p = p_.col(k);
  p = hx_;
  p.noalias() -= W.bottomLeftCorner(nx, nu) * tu_;
}

bool RiccatiNewtonSolver::forwardSquareRoot(const LtvQp& qp, const NewtonSystem& sys,
                                            NewtonStep& step) {
  const int N = d_.N, nx = d_.nx, nu = d_.nu;
  step.dx.col(0).setZero();
  for (int k = 0; k < N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    const Matrix& W = factor_W_[idx(k)];
    // du = -Luu^-T (Lxu^T dx + l)
    tu_ = l_.col(k);
    tu_.noalias() += W.bottomLeftCorner(nx, nu).transpose() * step.dx.col(k);
    W.topLeftCorner(nu, nu).template triangularView<Eigen::Lower>().transpose().solveInPlace(tu_);
    auto du = step.du.col(k);
    du = -tu_;
    auto dxn = step.dx.col(k + 1);
    dxn = sys.c.col(k);
    dxn.noalias() += s.A * step.dx.col(k);
    dxn.noalias() += s.B * du;
    const auto L = factorOfP(k + 1).triangularView<Eigen::Lower>();
    hx_.noalias() = L.transpose() * dxn;
    auto dpi = step.dpi.col(k);
    dpi = p_.col(k + 1);
    dpi.noalias() += L * hx_;
  }
  return step.dx.allFinite() && step.du.allFinite() && step.dpi.allFinite();
}

bool RiccatiNewtonSolver::factorClassic(const LtvQp& qp, const NewtonSystem& sys) {
  const int N = d_.N, nu = d_.nu, ne = d_.ne;
  P_[idx(N)] = sys.Hxx[idx(N)];
  P_[idx(N)].diagonal() += sys.dxx.col(N);
  for (int k = N - 1; k >= 0; --k) {
    const LtvQpStage& s = qp.stage(k);
    const Matrix& Pn = P_[idx(k) + 1];
    PA_.noalias() = Pn * s.A;
    PB_.noalias() = Pn * s.B;
    Hxx_ = sys.Hxx[idx(k)];
    Hxx_.diagonal() += sys.dxx.col(k);
    Hxx_.noalias() += s.A.transpose() * PA_;
    Hux_ = sys.Hux[idx(k)];
    Hux_.noalias() += s.B.transpose() * PA_;
    Huu_ = sys.Huu[idx(k)];
    Huu_.diagonal() += sys.duu.col(k);
    Huu_.noalias() += s.B.transpose() * PB_;
    Matrix& K = K_[idx(k)];
    Matrix& P = P_[idx(k)];
    if (ne == 0) {
      Eigen::LLT<Matrix>& llt = llt_[idx(k)];
      llt.compute(Huu_);
      if (llt.info() != Eigen::Success) return false;
      K = Hux_;
      llt.solveInPlace(K);
      K = -K;
      // P = Hxx - Hux^T Huu^-1 Hux = Hxx + Hux^T K
      Hxx_.noalias() += Hux_.transpose() * K;
    } else {
      // Stage KKT [Huu F^T; F 0][du; dnu] = [-Hux dx - hu; f - E dx].
      kkt_.topLeftCorner(nu, nu) = Huu_;
      kkt_.topRightCorner(nu, ne) = s.F.transpose();
      kkt_.bottomLeftCorner(ne, nu) = s.F;
      kkt_.bottomRightCorner(ne, ne).setZero();
      Eigen::PartialPivLU<Matrix>& lu = lu_[idx(k)];
      lu.compute(kkt_);
      // Only an exactly singular system is rejected (F without full row rank): near the
      // solution the barrier terms make this matrix badly scaled by design, and a relative pivot
      // test would reject steps that are accurate.
      const auto pivots = lu.matrixLU().diagonal().cwiseAbs();
      if (!(pivots.minCoeff() > 0.0) || !lu.matrixLU().allFinite()) return false;
      kkt_rhs_.topRows(nu) = -Hux_;
      kkt_rhs_.bottomRows(ne) = -s.E;
      kkt_sol_.noalias() = lu.solve(kkt_rhs_);
      K = kkt_sol_.topRows(nu);
      Knu_[idx(k)] = kkt_sol_.bottomRows(ne);
      // With u = K x + k the cost-to-go is [I; K]^T H [I; K]; UX = Hux + Huu K is kept for the
      // gradient pass.
      Matrix& UX = UX_[idx(k)];
      UX = Hux_;
      UX.noalias() += Huu_ * K;
      Hxx_.noalias() += Hux_.transpose() * K;
      Hxx_.noalias() += K.transpose() * UX;
    }
    P = 0.5 * (Hxx_ + Hxx_.transpose());
    if (!P.allFinite()) return false;
  }
  return true;
}

bool RiccatiNewtonSolver::solveClassic(const LtvQp& qp, const NewtonSystem& sys, NewtonStep& step) {
  const int N = d_.N, nu = d_.nu, ne = d_.ne;
  p_.col(N) = sys.gx.col(N);
  for (int k = N - 1; k >= 0; --k) {
    const LtvQpStage& s = qp.stage(k);
    tx_ = p_.col(k + 1);
    tx_.noalias() += P_[idx(k) + 1] * sys.c.col(k);
    hx_ = sys.gx.col(k);
    hx_.noalias() += s.A.transpose() * tx_;
    hu_ = sys.gu.col(k);
    hu_.noalias() += s.B.transpose() * tx_;
    auto p = p_.col(k);
    if (ne == 0) {
      tu_ = hu_;
      llt_[idx(k)].solveInPlace(tu_);
      k_.col(k) = -tu_;
      p = hx_;
    } else {
      rhs_e_.head(nu) = -hu_;
      rhs_e_.tail(ne) = sys.f.col(k);
      sol_e_.noalias() = lu_[idx(k)].solve(rhs_e_);
      k_.col(k) = sol_e_.head(nu);
      knu_.col(k) = sol_e_.tail(ne);
      p = hx_;
      p.noalias() += UX_[idx(k)].transpose() * k_.col(k);
    }
    p.noalias() += K_[idx(k)].transpose() * hu_;
  }
  step.dx.col(0).setZero();
  for (int k = 0; k < N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    auto du = step.du.col(k);
    du = k_.col(k);
    du.noalias() += K_[idx(k)] * step.dx.col(k);
    if (ne > 0) {
      auto dnu = step.dnu.col(k);
      dnu = knu_.col(k);
      dnu.noalias() += Knu_[idx(k)] * step.dx.col(k);
    }
    auto dxn = step.dx.col(k + 1);
    dxn = sys.c.col(k);
    dxn.noalias() += s.A * step.dx.col(k);
    dxn.noalias() += s.B * du;
    auto dpi = step.dpi.col(k);
    dpi = p_.col(k + 1);
    dpi.noalias() += P_[idx(k) + 1] * dxn;
  }
  return step.dx.allFinite() && step.du.allFinite() && step.dpi.allFinite();
}

RiccatiIpmSolver::RiccatiIpmSolver(const LtvQpDimensions& dims, const QpSettings& settings)
    : LtvQpSolver(dims, settings), engine_(dims), riccati_(dims) {}

void RiccatiIpmSolver::doSolve(const LtvQp& qp, QpResult& result) {
  engine_.solve(qp, settings(), riccati_, result);
}

LtvQpSolverFactory riccatiIpmSolverFactory() {
  return
      [](const LtvQpDimensions& dims, const QpSettings& settings) -> std::unique_ptr<LtvQpSolver> {
        return std::make_unique<RiccatiIpmSolver>(dims, settings);
      };
}

}  // namespace octane::solvers
