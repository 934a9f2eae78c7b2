#include "octane/solvers/qp/interior_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "octane/solvers/blas/dense_kernels.hpp"

namespace octane::solvers {
namespace {

using Index = Eigen::Index;

std::size_t idx(int k) { return static_cast<std::size_t>(k); }

double maxAbs(const Eigen::Ref<const Matrix>& m) {
  return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff();
}

// max |a - b| without forming a - b.
template <typename A, typename B>
double maxAbsDiff(const A& a, const B& b) {
  return a.size() == 0 ? 0.0 : (a - b).cwiseAbs().maxCoeff();
}

}  // namespace

NewtonSystem::NewtonSystem(const LtvQpDimensions& d)
    : Hxx(idx(d.N) + 1, Matrix::Zero(d.nx, d.nx)),
      Hux(idx(d.N), Matrix::Zero(d.nu, d.nx)),
      Huu(idx(d.N), Matrix::Zero(d.nu, d.nu)),
      dxx(Matrix::Zero(d.nx, d.N + 1)),
      duu(Matrix::Zero(d.nu, d.N)),
      gx(Matrix::Zero(d.nx, d.N + 1)),
      gu(Matrix::Zero(d.nu, d.N)),
      c(Matrix::Zero(d.nx, d.N)),
      f(Matrix::Zero(d.ne, d.N)) {}

NewtonStep::NewtonStep(const LtvQpDimensions& d)
    : dx(Matrix::Zero(d.nx, d.N + 1)),
      du(Matrix::Zero(d.nu, d.N)),
      dpi(Matrix::Zero(d.nx, d.N)),
      dnu(Matrix::Zero(d.ne, d.N)) {}

InteriorPointEngine::InteriorPointEngine(const LtvQpDimensions& dims)
    : d_(dims), sys_(dims), step_(dims) {
  d_.validate();
  const int N = d_.N, nx = d_.nx, nu = d_.nu;
  nxb_ = d_.state_bounds ? nx : 0;
  m_stage_ = nu + nxb_ + d_.ng;
  m_total_ = N * m_stage_ + nxb_ + d_.ng_terminal;
  dense_rows_ = d_.ng > 0 || d_.ng_terminal > 0;
  if (dense_rows_) {
    Q_.assign(idx(N) + 1, Matrix::Zero(nx, nx));
    S_.assign(idx(N), Matrix::Zero(nu, nx));
    R_.assign(idx(N), Matrix::Zero(nu, nu));
  }
  qx_ = Matrix::Zero(nx, N + 1);
  ru_ = Matrix::Zero(nu, N);
  x_ = Matrix::Zero(nx, N + 1);
  u_ = Matrix::Zero(nu, N);
  pi_ = Matrix::Zero(nx, N);
  nu_ = Matrix::Zero(d_.ne, N);
  x_keep_ = x_;
  u_keep_ = u_;
  pi_keep_ = pi_;
  nu_keep_ = nu_;
  const Index m = m_total_;
  for (Vector* v :
       {&s_l_,      &s_u_,        &lam_l_,     &lam_u_,    &lo_,         &hi_,         &mask_l_,
        &mask_u_,   &v_,          &rsl_,       &rsu_,      &dv_,         &ds_l_,       &ds_u_,
        &dlam_l_,   &dlam_u_,     &ds_l_aff_,  &ds_u_aff_, &dlam_l_aff_, &dlam_u_aff_, &beta_,
        &diag_,     &rcl_,        &rcu_,       &act_l_,    &act_u_,      &y_,          &s_l_keep_,
        &s_u_keep_, &lam_l_keep_, &lam_u_keep_}) {
    *v = Vector::Zero(m);
  }
  rLx_ = Matrix::Zero(nx, N + 1);
  rLu_ = Matrix::Zero(nu, N);
  rdyn_ = Matrix::Zero(nx, N);
  req_ = Matrix::Zero(d_.ne, N);
  dualx_ = Matrix::Zero(nx, N + 1);
  dualu_ = Matrix::Zero(nu, N);
  tmp_nx_ = Vector::Zero(nx);
  tmp_nu_ = Vector::Zero(nu);
  WC_ = Matrix::Zero(d_.nz, nx);
  WD_ = Matrix::Zero(d_.nz, nu);
  ze_ = Vector::Zero(d_.nz);
  wz_ = Vector::Zero(d_.nz);
  DG_ = Matrix::Zero(d_.ng, nx);
  DH_ = Matrix::Zero(d_.ng, nu);
  DGN_ = Matrix::Zero(d_.ng_terminal, nx);
}

// Row layout: stage k < N holds [u_k (nu) | x_k (nxb) | G x_k + H u_k (ng)], the terminal block
// [x_N (nxb) | G_N x_N (ng_terminal)].
QpRowId InteriorPointEngine::rowId(int flat, bool upper) const {
  QpRowId id;
  id.upper = upper;
  if (flat < d_.N * m_stage_) {
    id.stage = flat / m_stage_;
    const int j = flat % m_stage_;
    if (j < d_.nu) {
      id.kind = QpRowId::Kind::InputBound;
      id.index = j;
    } else if (j < d_.nu + nxb_) {
      id.kind = QpRowId::Kind::StateBound;
      id.index = j - d_.nu;
    } else {
      id.kind = QpRowId::Kind::General;
      id.index = j - d_.nu - nxb_;
    }
  } else {
    id.stage = d_.N;
    const int j = flat - d_.N * m_stage_;
    if (j < nxb_) {
      id.kind = QpRowId::Kind::StateBound;
      id.index = j;
    } else {
      id.kind = QpRowId::Kind::General;
      id.index = j - nxb_;
    }
  }
  return id;
}

void InteriorPointEngine::foldCost(const LtvQp& qp) {
  cost_constant_ = 0.0;
  std::vector<Matrix>& Q = costQ();
  std::vector<Matrix>& S = costS();
  std::vector<Matrix>& R = costR();
  for (int k = 0; k < d_.N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    Q[idx(k)] = s.Q;
    S[idx(k)] = s.S;
    R[idx(k)] = s.R;
    qx_.col(k) = s.q;
    ru_.col(k) = s.r;
    if (d_.nz > 0) {
      WC_.noalias() = s.W * s.Cz;
      WD_.noalias() = s.W * s.Dz;
      ze_ = s.ez - s.z_ref;
      blas::transposedTimesAdd(s.Cz, WC_, Q[idx(k)]);
      blas::transposedTimesAdd(s.Dz, WC_, S[idx(k)]);
      blas::transposedTimesAdd(s.Dz, WD_, R[idx(k)]);
      qx_.col(k).noalias() += WC_.transpose() * ze_;
      ru_.col(k).noalias() += WD_.transpose() * ze_;
      wz_.noalias() = s.W * ze_;
      cost_constant_ += 0.5 * ze_.dot(wz_);
    }
  }
  Q[idx(d_.N)] = qp.terminal().Q;
  qx_.col(d_.N) = qp.terminal().q;
}

bool InteriorPointEngine::setBounds(const LtvQp& qp, QpResult& result) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const int nu = d_.nu, ng = d_.ng;
  for (int k = 0; k < d_.N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    const Index o = static_cast<Index>(k) * m_stage_;
    lo_.segment(o, nu) = s.u_lb;
    hi_.segment(o, nu) = s.u_ub;
    if (k == 0) {
      // x_0 is fixed: its bounds are not decision constraints.
      lo_.segment(o + nu, nxb_).setConstant(-inf);
      hi_.segment(o + nu, nxb_).setConstant(inf);
    } else {
      lo_.segment(o + nu, nxb_) = s.x_lb;
      hi_.segment(o + nu, nxb_) = s.x_ub;
    }
    lo_.segment(o + nu + nxb_, ng) = s.d_lo;
    hi_.segment(o + nu + nxb_, ng) = s.d_hi;
  }
  const Index o = static_cast<Index>(d_.N) * m_stage_;
  lo_.segment(o, nxb_) = qp.terminal().x_lb;
  hi_.segment(o, nxb_) = qp.terminal().x_ub;
  lo_.segment(o + nxb_, d_.ng_terminal) = qp.terminal().d_lo;
  hi_.segment(o + nxb_, d_.ng_terminal) = qp.terminal().d_hi;
  m_active_ = 0;
  for (Index i = 0; i < m_total_; ++i) {
    mask_l_[i] = std::isfinite(lo_[i]) ? 1.0 : 0.0;
    mask_u_[i] = std::isfinite(hi_[i]) ? 1.0 : 0.0;
    m_active_ += static_cast<int>(mask_l_[i] + mask_u_[i]);
    if (lo_[i] > hi_[i] || lo_[i] == inf || hi_[i] == -inf) {
      result.infeasible_row = rowId(static_cast<int>(i), false);
      return false;
    }
  }
  return true;
}

// out = C w for w = (X, U): the value of every row of the layout above.
void InteriorPointEngine::rowValues(const LtvQp& qp, const Matrix& X, const Matrix& U,
                                    Vector& out) const {
  const int nu = d_.nu, ng = d_.ng;
  for (int k = 0; k < d_.N; ++k) {
    const Index o = static_cast<Index>(k) * m_stage_;
    out.segment(o, nu) = U.col(k);
    out.segment(o + nu, nxb_) = X.col(k).head(nxb_);
    if (ng > 0) {
      const LtvQpStage& s = qp.stage(k);
      auto g = out.segment(o + nu + nxb_, ng);
      g.noalias() = s.G * X.col(k);
      g.noalias() += s.H * U.col(k);
    }
  }
  const Index o = static_cast<Index>(d_.N) * m_stage_;
  out.segment(o, nxb_) = X.col(d_.N).head(nxb_);
  if (d_.ng_terminal > 0) {
    out.segment(o + nxb_, d_.ng_terminal).noalias() = qp.terminal().G * X.col(d_.N);
  }
}

void InteriorPointEngine::computeRowValues(const LtvQp& qp) { rowValues(qp, x_, u_, v_); }

void InteriorPointEngine::coldStart(const LtvQp& qp, const QpSettings& settings) {
  x_.setZero();
  x_.col(0) = qp.x0();
  u_.setZero();
  // Inputs start at the point of their box nearest to zero.
  for (int k = 0; k < d_.N; ++k) {
    const Index o = static_cast<Index>(k) * m_stage_;
    for (int i = 0; i < d_.nu; ++i) {
      const double lo = lo_[o + i], hi = hi_[o + i];
      if (lo > 0.0) u_(i, k) = std::isfinite(hi) ? 0.5 * (lo + hi) : lo + 1.0;
      if (hi < 0.0) u_(i, k) = std::isfinite(lo) ? 0.5 * (lo + hi) : hi - 1.0;
    }
  }
  pi_.setZero();
  nu_.setZero();
  computeRowValues(qp);
  const double s0 = settings.initial_slack;
  for (Index i = 0; i < m_total_; ++i) {
    s_l_[i] = mask_l_[i] > 0.0 ? std::max(v_[i] - lo_[i], s0) : 1.0;
    s_u_[i] = mask_u_[i] > 0.0 ? std::max(hi_[i] - v_[i], s0) : 1.0;
    lam_l_[i] = mask_l_[i] > 0.0 ? s0 : 0.0;
    lam_u_[i] = mask_u_[i] > 0.0 ? s0 : 0.0;
  }
}

void InteriorPointEngine::warmStart(const LtvQp& qp, const QpSettings& settings) {
  x_.col(0) = qp.x0();
  const double push = settings.warm_start_push;
  for (Index i = 0; i < m_total_; ++i) {
    s_l_[i] = mask_l_[i] > 0.0 ? std::max(s_l_[i], push) : 1.0;
    s_u_[i] = mask_u_[i] > 0.0 ? std::max(s_u_[i], push) : 1.0;
    lam_l_[i] = mask_l_[i] > 0.0 ? std::max(lam_l_[i], push) : 0.0;
    lam_u_[i] = mask_u_[i] > 0.0 ? std::max(lam_u_[i], push) : 0.0;
  }
}

void InteriorPointEngine::shiftWarmStart() {
  if (!have_iterate_) return;
  const int N = d_.N;
  for (int k = 0; k < N; ++k) x_.col(k) = x_.col(k + 1);
  for (int k = 0; k + 1 < N; ++k) {
    u_.col(k) = u_.col(k + 1);
    pi_.col(k) = pi_.col(k + 1);
    nu_.col(k) = nu_.col(k + 1);
    const Index o = static_cast<Index>(k) * m_stage_;
    for (Vector* v : {&s_l_, &s_u_, &lam_l_, &lam_u_}) {
      v->segment(o, m_stage_) = v->segment(o + m_stage_, m_stage_);
    }
  }
}

void InteriorPointEngine::computeResiduals(const LtvQp& qp) {
  const int N = d_.N, nu = d_.nu, ng = d_.ng;
  for (Index i = 0; i < m_total_; ++i) {
    rsl_[i] = mask_l_[i] > 0.0 ? v_[i] - lo_[i] - s_l_[i] : 0.0;
    rsu_[i] = mask_u_[i] > 0.0 ? hi_[i] - v_[i] - s_u_[i] : 0.0;
    beta_[i] = lam_l_[i] - lam_u_[i];  // net bound multiplier, reused below as C^T beta
  }
  // Multiplier part of the Lagrangian gradient: A^T pi_k - pi_{k-1} + E^T nu - C^T (lam_l - lam_u).
  for (int k = 0; k < N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    const Index o = static_cast<Index>(k) * m_stage_;
    auto dx = dualx_.col(k);
    auto du = dualu_.col(k);
    dx.noalias() = s.A.transpose() * pi_.col(k);
    if (k > 0) dx -= pi_.col(k - 1);
    du.noalias() = s.B.transpose() * pi_.col(k);
    if (d_.ne > 0) {
      dx.noalias() += s.E.transpose() * nu_.col(k);
      du.noalias() += s.F.transpose() * nu_.col(k);
    }
    du -= beta_.segment(o, nu);
    dx.head(nxb_) -= beta_.segment(o + nu, nxb_);
    if (ng > 0) {
      dx.noalias() -= s.G.transpose() * beta_.segment(o + nu + nxb_, ng);
      du.noalias() -= s.H.transpose() * beta_.segment(o + nu + nxb_, ng);
    }
    rdyn_.col(k).noalias() = s.A * x_.col(k);
    rdyn_.col(k).noalias() += s.B * u_.col(k);
    rdyn_.col(k) += s.c - x_.col(k + 1);
    if (d_.ne > 0) {
      req_.col(k).noalias() = s.E * x_.col(k);
      req_.col(k).noalias() += s.F * u_.col(k);
      req_.col(k) -= s.f;
    }
  }
  {
    const Index o = static_cast<Index>(N) * m_stage_;
    auto dx = dualx_.col(N);
    dx = -pi_.col(N - 1);
    dx.head(nxb_) -= beta_.segment(o, nxb_);
    if (d_.ng_terminal > 0) {
      dx.noalias() -= qp.terminal().G.transpose() * beta_.segment(o + nxb_, d_.ng_terminal);
    }
  }
  // Cost part: H w + g.
  const std::vector<Matrix>& Q = costQ();
  const std::vector<Matrix>& S = costS();
  const std::vector<Matrix>& R = costR();
  for (int k = 0; k <= N; ++k) {
    auto rx = rLx_.col(k);
    rx = dualx_.col(k) + qx_.col(k);
    rx.noalias() += Q[idx(k)] * x_.col(k);
    if (k < N) {
      rx.noalias() += S[idx(k)].transpose() * u_.col(k);
      auto ru = rLu_.col(k);
      ru = dualu_.col(k) + ru_.col(k);
      ru.noalias() += S[idx(k)] * x_.col(k);
      ru.noalias() += R[idx(k)] * u_.col(k);
    }
  }
}

// Farkas value t of the dual iterate (see docs/qp.md): for any feasible point w,
// t + rho^T w <= 0 where rho is the multiplier part of the Lagrangian gradient.
double InteriorPointEngine::certificateValue(const LtvQp& qp) const {
  double t = qp.x0().dot(dualx_.col(0));
  for (int k = 0; k < d_.N; ++k) {
    t += qp.stage(k).c.dot(pi_.col(k));
    if (d_.ne > 0) t -= qp.stage(k).f.dot(nu_.col(k));
  }
  for (Index i = 0; i < m_total_; ++i) {
    if (mask_l_[i] > 0.0) t += lo_[i] * lam_l_[i];
    if (mask_u_[i] > 0.0) t -= hi_[i] * lam_u_[i];
  }
  return t;
}

// RowTerms::None leaves out the rows' terms: the Hessian of the QP without its inequalities.
void InteriorPointEngine::buildHessian(const LtvQp& qp, RowTerms terms) {
  const bool rows = terms != RowTerms::None;
  const int N = d_.N, nu = d_.nu, ng = rows ? d_.ng : 0;
  if (terms == RowTerms::Barrier) {
    for (Index i = 0; i < m_total_; ++i) {
      diag_[i] = mask_l_[i] * lam_l_[i] / s_l_[i] + mask_u_[i] * lam_u_[i] / s_u_[i];
    }
  } else if (terms == RowTerms::None) {
    diag_.setZero();
  }
  // The bound rows' terms are diagonal (NewtonSystem::duu, dxx); only general rows change the
  // blocks themselves, which then start from the cost's copies.
  for (int k = 0; k < N; ++k) {
    const Index o = static_cast<Index>(k) * m_stage_;
    sys_.duu.col(k) = diag_.segment(o, nu);
    sys_.dxx.col(k).head(nxb_) = diag_.segment(o + nu, nxb_);
    sys_.dxx.col(k).tail(d_.nx - nxb_).setZero();
    if (dense_rows_) {
      Matrix& Hxx = sys_.Hxx[idx(k)];
      Matrix& Hux = sys_.Hux[idx(k)];
      Matrix& Huu = sys_.Huu[idx(k)];
      Hxx = Q_[idx(k)];
      Hux = S_[idx(k)];
      Huu = R_[idx(k)];
      if (ng > 0) {
        const LtvQpStage& s = qp.stage(k);
        const auto dg = diag_.segment(o + nu + nxb_, ng);
        DG_.noalias() = dg.asDiagonal() * s.G;
        DH_.noalias() = dg.asDiagonal() * s.H;
        Hxx.noalias() += s.G.transpose() * DG_;
        Hux.noalias() += s.H.transpose() * DG_;
        Huu.noalias() += s.H.transpose() * DH_;
      }
    }
  }
  const Index o = static_cast<Index>(N) * m_stage_;
  sys_.dxx.col(N).head(nxb_) = diag_.segment(o, nxb_);
  sys_.dxx.col(N).tail(d_.nx - nxb_).setZero();
  if (dense_rows_) {
    Matrix& HxxN = sys_.Hxx[idx(N)];
    HxxN = Q_[idx(N)];
    if (rows && d_.ng_terminal > 0) {
      DGN_.noalias() = diag_.segment(o + nxb_, d_.ng_terminal).asDiagonal() * qp.terminal().G;
      HxxN.noalias() += qp.terminal().G.transpose() * DGN_;
    }
  }
  sys_.c = rdyn_;
  sys_.f = -req_;
}

// Eliminating ds and dlam from the Newton equations leaves the LQ problem of NewtonSystem with
// gradient r_L - C^T beta, beta = (rc_l - lam_l rs_l) / s_l - (rc_u - lam_u rs_u) / s_u.
void InteriorPointEngine::buildGradient(const LtvQp& qp, bool corrector, double sigma_mu) {
  for (Index i = 0; i < m_total_; ++i) {
    double tl = 0.0, tu = 0.0;
    if (corrector) {
      tl = sigma_mu - ds_l_aff_[i] * dlam_l_aff_[i];
      tu = sigma_mu - ds_u_aff_[i] * dlam_u_aff_[i];
    }
    rcl_[i] = mask_l_[i] * (tl - s_l_[i] * lam_l_[i]);
    rcu_[i] = mask_u_[i] * (tu - s_u_[i] * lam_u_[i]);
    beta_[i] =
        (rcl_[i] - lam_l_[i] * rsl_[i]) / s_l_[i] - (rcu_[i] - lam_u_[i] * rsu_[i]) / s_u_[i];
  }
  sys_.gx = rLx_;
  sys_.gu = rLu_;
  subtractRowsTransposed(qp, beta_);
}

void InteriorPointEngine::subtractRowsTransposed(const LtvQp& qp, const Vector& w) {
  const int N = d_.N, nu = d_.nu, ng = d_.ng;
  for (int k = 0; k < N; ++k) {
    const Index o = static_cast<Index>(k) * m_stage_;
    auto gx = sys_.gx.col(k);
    auto gu = sys_.gu.col(k);
    gu -= w.segment(o, nu);
    gx.head(nxb_) -= w.segment(o + nu, nxb_);
    if (ng > 0) {
      const LtvQpStage& s = qp.stage(k);
      gx.noalias() -= s.G.transpose() * w.segment(o + nu + nxb_, ng);
      gu.noalias() -= s.H.transpose() * w.segment(o + nu + nxb_, ng);
    }
  }
  const Index o = static_cast<Index>(N) * m_stage_;
  auto gx = sys_.gx.col(N);
  gx.head(nxb_) -= w.segment(o, nxb_);
  if (d_.ng_terminal > 0) {
    gx.noalias() -= qp.terminal().G.transpose() * w.segment(o + nxb_, d_.ng_terminal);
  }
}

void InteriorPointEngine::recoverBoundSteps(const LtvQp& qp) {
  rowValues(qp, step_.dx, step_.du, dv_);
  for (Index i = 0; i < m_total_; ++i) {
    ds_l_[i] = mask_l_[i] * (dv_[i] + rsl_[i]);
    ds_u_[i] = mask_u_[i] * (rsu_[i] - dv_[i]);
    dlam_l_[i] = mask_l_[i] * (rcl_[i] - lam_l_[i] * ds_l_[i]) / s_l_[i];
    dlam_u_[i] = mask_u_[i] * (rcu_[i] - lam_u_[i] * ds_u_[i]) / s_u_[i];
  }
}

// Near the solution the barrier terms of active rows reach 1e10 and more, and rounding can make
// a Cholesky pivot of the (positive definite) stage matrices non-positive. Then the Hessian is
// regularised by a small multiple of its largest diagonal entry (1e-12, 1e-10, 1e-8 in turn):
// the step becomes an inexact Newton step, while convergence is still judged on the exact
// residuals. With step, each attempt also solves for it (NewtonStepSolver::factorAndSolve), and
// a step that is not finite counts as a failed attempt.
bool InteriorPointEngine::factorWithRetry(NewtonStepSolver& backend, const LtvQp& qp,
                                          NewtonStep* step) {
  auto attempt = [&] {
    return step != nullptr ? backend.factorAndSolve(qp, sys_, *step) : backend.factor(qp, sys_);
  };
  if (attempt()) return true;
  double scale = 1.0;
  for (int k = 0; k <= d_.N; ++k) {
    scale = std::max(scale, (sys_.Hxx[idx(k)].diagonal() + sys_.dxx.col(k)).cwiseAbs().maxCoeff());
  }
  for (int k = 0; k < d_.N; ++k) {
    scale = std::max(scale, (sys_.Huu[idx(k)].diagonal() + sys_.duu.col(k)).cwiseAbs().maxCoeff());
  }
  double added = 0.0;
  for (double relative : {1e-12, 1e-10, 1e-8}) {
    const double delta = relative * scale - added;
    sys_.dxx.rightCols(d_.N).array() += delta;
    sys_.duu.array() += delta;
    added += delta;
    if (attempt()) return true;
  }
  return false;
}

double InteriorPointEngine::maxStep() const {
  double alpha = 1.0;
  for (Index i = 0; i < m_total_; ++i) {
    if (ds_l_[i] < 0.0) alpha = std::min(alpha, -s_l_[i] / ds_l_[i]);
    if (ds_u_[i] < 0.0) alpha = std::min(alpha, -s_u_[i] / ds_u_[i]);
    if (dlam_l_[i] < 0.0) alpha = std::min(alpha, -lam_l_[i] / dlam_l_[i]);
    if (dlam_u_[i] < 0.0) alpha = std::min(alpha, -lam_u_[i] / dlam_u_[i]);
  }
  return alpha;
}

double InteriorPointEngine::objective(const LtvQp&) {
  const std::vector<Matrix>& Q = costQ();
  const std::vector<Matrix>& S = costS();
  const std::vector<Matrix>& R = costR();
  double J = cost_constant_;
  for (int k = 0; k <= d_.N; ++k) {
    const auto x = x_.col(k);
    tmp_nx_.noalias() = Q[idx(k)] * x;
    J += 0.5 * x.dot(tmp_nx_) + qx_.col(k).dot(x);
    if (k < d_.N) {
      const auto u = u_.col(k);
      tmp_nu_.noalias() = S[idx(k)] * x;
      tmp_nu_.noalias() += 0.5 * R[idx(k)] * u;
      J += u.dot(tmp_nu_) + ru_.col(k).dot(u);
    }
  }
  return J;
}

void InteriorPointEngine::fillResult(const LtvQp& qp, QpResult& r) {
  const int N = d_.N, nx = d_.nx, nu = d_.nu, ng = d_.ng;
  r.x = x_;
  r.u = u_;
  r.costate = pi_;
  r.eq_multiplier = nu_;
  r.input_multiplier.resize(nu, N);
  r.state_multiplier.resize(nx, N + 1);
  r.row_multiplier.resize(ng, N);
  r.terminal_row_multiplier.resize(d_.ng_terminal);
  r.state_multiplier.setZero();
  for (int k = 0; k < N; ++k) {
    const Index o = static_cast<Index>(k) * m_stage_;
    r.input_multiplier.col(k) = lam_u_.segment(o, nu) - lam_l_.segment(o, nu);
    r.state_multiplier.col(k).head(nxb_) =
        lam_u_.segment(o + nu, nxb_) - lam_l_.segment(o + nu, nxb_);
    r.row_multiplier.col(k) = lam_u_.segment(o + nu + nxb_, ng) - lam_l_.segment(o + nu + nxb_, ng);
  }
  const Index o = static_cast<Index>(N) * m_stage_;
  r.state_multiplier.col(N).head(nxb_) = lam_u_.segment(o, nxb_) - lam_l_.segment(o, nxb_);
  r.terminal_row_multiplier =
      lam_u_.segment(o + nxb_, d_.ng_terminal) - lam_l_.segment(o + nxb_, d_.ng_terminal);
  r.objective = objective(qp);
}

void InteriorPointEngine::locateInfeasibleRow(QpResult& result) const {
  double best = -1.0;
  for (Index i = 0; i < m_total_; ++i) {
    for (bool upper : {false, true}) {
      const double lam = upper ? lam_u_[i] : lam_l_[i];
      if (lam > best) {
        best = lam;
        result.infeasible_row = rowId(static_cast<int>(i), upper);
      }
    }
  }
}

InteriorPointEngine::Measures InteriorPointEngine::measure() const {
  const int N = d_.N;
  Measures m{};
  m.stationarity = std::max(maxAbs(rLx_.rightCols(N)), maxAbs(rLu_));
  m.primal = std::max({maxAbs(rdyn_), maxAbs(req_), maxAbs(rsl_), maxAbs(rsu_)});
  m.gap = 0.0;
  m.worst_pair = 0.0;
  for (Index i = 0; i < m_total_; ++i) {
    const double pl = mask_l_[i] * s_l_[i] * lam_l_[i], pu = mask_u_[i] * s_u_[i] * lam_u_[i];
    m.gap += pl + pu;
    m.worst_pair = std::max({m.worst_pair, pl, pu});
  }
  // Stationarity relative to the size of the two parts of the Lagrangian gradient (cost and
  // multiplier terms), which cancel at the solution: an absolute 1e-9 is below rounding when
  // they are large.
  m.stationarity_scale =
      std::max({1.0, maxAbsDiff(rLx_.rightCols(N), dualx_.rightCols(N)), maxAbsDiff(rLu_, dualu_),
                maxAbs(dualx_.rightCols(N)), maxAbs(dualu_)});
  return m;
}

// A row is active when its multiplier exceeds its slack (at a solution one of the two is ~0).
bool InteriorPointEngine::hasActiveRow() const {
  for (Index i = 0; i < m_total_; ++i) {
    if (mask_l_[i] > 0.0 && lam_l_[i] > s_l_[i]) return true;
    if (mask_u_[i] > 0.0 && lam_u_[i] > s_u_[i]) return true;
  }
  return false;
}

void InteriorPointEngine::absoluteSystem(const LtvQp& qp) {
  const int N = d_.N;
  const Vector& x0 = qp.x0();
  sys_.gx = qx_;
  sys_.gu = ru_;
  for (int k = 0; k < N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    sys_.c.col(k) = s.c;
    if (d_.ne > 0) sys_.f.col(k) = s.f;
  }
  // x_0 is data: its terms move to the right-hand side (the Hessian blocks include any row terms).
  const LtvQpStage& s = qp.stage(0);
  sys_.gx.col(0).noalias() += sys_.Hxx[0] * x0;
  sys_.gx.col(0) += sys_.dxx.col(0).cwiseProduct(x0);
  sys_.gu.col(0).noalias() += sys_.Hux[0] * x0;
  sys_.c.col(0).noalias() += s.A * x0;
  if (d_.ne > 0) sys_.f.col(0).noalias() -= s.E * x0;
}

// QpSettings::try_active_set: a primal-dual active-set method started from the rows active in the
// stored iterate (multiplier above slack). Each pass factorises the Newton Hessian with its
// working rows held at their bounds b by a quadratic penalty rho/2 (C w - b)^2, then refines from
// the stored iterate: each round computes the residuals of the exact working-set KKT system
// (stationarity with the working rows' multipliers y, dynamics, equalities, C_A w - b) from the
// data and solves the penalised system for their correction (one more solve of the same
// factorisation; y += rho (C dw + C w - b)). The error shrinks by about the ratio of the QP's
// curvature to rho each round, and the fixed point is the working-set solution itself, not the
// penalised one. The candidate becomes an iterate with the working rows' slacks zero and
// multipliers max(0, +-y) (the other rows': slacks at their distance to the bounds, multipliers
// zero) and is accepted only if it meets the interior point's own three tolerances with no
// wrong-signed multiplier: then it is a KKT point of the convex QP, i.e. its solution. Otherwise
// the rows it violates join the working set and the rows whose multiplier has the wrong sign
// leave it, and the next pass runs (at most kMaxPasses). If no pass is accepted the stored
// iterate is restored for the interior point and false returned.
bool InteriorPointEngine::solveActiveSet(const LtvQp& qp, const QpSettings& settings,
                                         NewtonStepSolver& backend, QpResult& result) {
  // rho against the largest diagonal of the cost: large enough for a fast refinement, small
  // enough that the penalised factorisation stays accurate to a few digits (it only has to be a
  // good preconditioner: the residuals it corrects are computed from the data).
  constexpr double kRelativePenalty = 1e4;
  constexpr int kMaxRounds = 8;
  constexpr int kMaxPasses = 3;
  int active = 0;
  for (Index i = 0; i < m_total_; ++i) {
    act_l_[i] = mask_l_[i] > 0.0 && lam_l_[i] > s_l_[i] ? 1.0 : 0.0;
    act_u_[i] = mask_u_[i] > 0.0 && lam_u_[i] > s_u_[i] ? 1.0 : 0.0;
    if (act_l_[i] > 0.0 && act_u_[i] > 0.0) {  // both sides only for lo == hi: one target
      if (lo_[i] != hi_[i]) return false;
      act_u_[i] = 0.0;
    }
    active += static_cast<int>(act_l_[i] + act_u_[i]);
    // y: the signed multiplier, lam_u - lam_l (> 0 on an active upper side)
    y_[i] = act_l_[i] + act_u_[i] > 0.0 ? lam_u_[i] - lam_l_[i] : 0.0;
  }
  if (active == 0) return false;
  double scale = 1.0;
  for (const Matrix& H : costQ()) scale = std::max(scale, H.diagonal().cwiseAbs().maxCoeff());
  for (const Matrix& H : costR()) scale = std::max(scale, H.diagonal().cwiseAbs().maxCoeff());
  const double rho = kRelativePenalty * scale;
  const Vector& x0 = qp.x0();
  // The stored iterate is kept aside for the interior point.
  x_keep_ = x_;
  u_keep_ = u_;
  pi_keep_ = pi_;
  nu_keep_ = nu_;
  s_l_keep_ = s_l_;
  s_u_keep_ = s_u_;
  lam_l_keep_ = lam_l_;
  lam_u_keep_ = lam_u_;
  bool accepted = false;
  for (int pass = 1; pass <= kMaxPasses && !accepted; ++pass) {
    for (Index i = 0; i < m_total_; ++i) diag_[i] = (act_l_[i] + act_u_[i]) * rho;
    buildHessian(qp, RowTerms::Given);
    if (!backend.factor(qp, sys_)) break;
    // Refinement from the stored iterate (x_0 replaced): each round solves the penalised system
    // for the correction of the residuals of the exact working-set KKT system (stationarity with
    // y, dynamics, equalities, C_A w = b), computed from the data, so that its fixed point is
    // that system's solution whatever the rounding of the penalised factorisation.
    x_.col(0) = x0;
    bool solved = false;
    for (int round = 0; round < kMaxRounds; ++round) {
      computeRowValues(qp);
      for (Index i = 0; i < m_total_; ++i) {
        lam_l_[i] = act_l_[i] > 0.0 ? -y_[i] : 0.0;  // signed while refining
        lam_u_[i] = act_u_[i] > 0.0 ? y_[i] : 0.0;
        s_l_[i] = 1.0;
        s_u_[i] = 1.0;
        const double b = act_l_[i] > 0.0 ? lo_[i] : hi_[i];
        dv_[i] = act_l_[i] + act_u_[i] > 0.0 ? v_[i] - b : 0.0;  // C_A w - b, kept for y
      }
      computeResiduals(qp);  // (uses beta_ as scratch)
      beta_ = -rho * dv_;
      const double stat = std::max(maxAbs(rLx_.rightCols(d_.N)), maxAbs(rLu_));
      const double prim = std::max({maxAbs(rdyn_), maxAbs(req_), maxAbs(dv_)});
      if (!std::isfinite(stat) || !std::isfinite(prim)) break;
      const Measures m0 = measure();
      if (round > 0 && stat <= 1e-3 * settings.tol_stationarity * m0.stationarity_scale &&
          prim <= 1e-3 * settings.tol_primal) {
        solved = true;
        break;
      }
      sys_.gx = rLx_;
      sys_.gu = rLu_;
      subtractRowsTransposed(qp, beta_);
      sys_.c = rdyn_;
      sys_.f = -req_;
      if (!backend.solve(qp, sys_, step_)) break;
      x_.rightCols(d_.N) += step_.dx.rightCols(d_.N);
      u_ += step_.du;
      pi_ += step_.dpi;
      nu_ += step_.dnu;
      rowValues(qp, step_.dx, step_.du, rcl_);  // C dw (rcl_ is scratch here)
      for (Index i = 0; i < m_total_; ++i) {
        if (act_l_[i] + act_u_[i] > 0.0) y_[i] += rho * (rcl_[i] + dv_[i]);
      }
      solved = round + 1 == kMaxRounds;  // judged below on the tolerances in any case
    }
    if (!solved) break;
    computeRowValues(qp);
    for (Index i = 0; i < m_total_; ++i) {
      s_l_[i] = mask_l_[i] > 0.0 ? std::max(v_[i] - lo_[i], 0.0) : 1.0;
      s_u_[i] = mask_u_[i] > 0.0 ? std::max(hi_[i] - v_[i], 0.0) : 1.0;
      lam_l_[i] = 0.0;
      lam_u_[i] = 0.0;
      if (act_l_[i] > 0.0) {
        s_l_[i] = 0.0;
        lam_l_[i] = std::max(-y_[i], 0.0);
        if (lo_[i] == hi_[i]) {
          s_u_[i] = 0.0;
          lam_u_[i] = std::max(y_[i], 0.0);
        }
      } else if (act_u_[i] > 0.0) {
        s_u_[i] = 0.0;
        lam_u_[i] = std::max(y_[i], 0.0);
      }
    }
    computeResiduals(qp);
    const Measures m = measure();
    result.iterations = pass;
    // The interior point keeps every multiplier >= 0; here a working row whose multiplier has the
    // wrong sign must leave the set, however small the stationarity error of clamping it looks
    // against a large cost (the solution moves when it is released). Only rounding is forgiven.
    const double sign_tol = 1e-3 * settings.tol_stationarity * m.stationarity_scale;
    bool signs_ok = true;
    for (Index i = 0; i < m_total_ && signs_ok; ++i) {
      if (act_l_[i] > 0.0 && lo_[i] != hi_[i] && y_[i] > sign_tol) signs_ok = false;
      if (act_u_[i] > 0.0 && y_[i] < -sign_tol) signs_ok = false;
    }
    if (signs_ok && m.converged(settings)) {
      result.stationarity_residual = m.stationarity;
      result.primal_residual = m.primal;
      result.duality_gap = m.gap;
      accepted = true;
      break;
    }
    // The next working set: violated rows join, rows with a wrong-signed multiplier leave.
    bool changed = false;
    const double tol = settings.tol_primal;
    for (Index i = 0; i < m_total_; ++i) {
      if (act_l_[i] > 0.0) {
        if (y_[i] > sign_tol && lo_[i] != hi_[i]) {
          act_l_[i] = 0.0;
          y_[i] = 0.0;
          changed = true;
        }
      } else if (act_u_[i] > 0.0) {
        if (y_[i] < -sign_tol) {
          act_u_[i] = 0.0;
          y_[i] = 0.0;
          changed = true;
        }
      } else if (mask_l_[i] > 0.0 && v_[i] < lo_[i] - tol) {
        act_l_[i] = 1.0;
        changed = true;
      } else if (mask_u_[i] > 0.0 && v_[i] > hi_[i] + tol) {
        act_u_[i] = 1.0;
        changed = true;
      }
    }
    if (!changed) break;
  }
  if (accepted) return true;
  x_ = x_keep_;
  u_ = u_keep_;
  pi_ = pi_keep_;
  nu_ = nu_keep_;
  s_l_ = s_l_keep_;
  s_u_ = s_u_keep_;
  lam_l_ = lam_l_keep_;
  lam_u_ = lam_u_keep_;
  return false;
}

// QpSettings::try_unconstrained. One Newton step from (x_0, 0, ..., 0) with all multipliers zero
// and no barrier terms lands on the minimiser of the QP without its inequality rows (the step of
// a QP is exact). If that point satisfies every row to tol_primal, it is a KKT point of the full
// QP with zero bound multipliers, hence its solution (the QP is convex). Returns false and leaves
// the iterate untouched when the factorisation fails or a row is violated.
bool InteriorPointEngine::solveUnconstrained(const LtvQp& qp, const QpSettings& settings,
                                             NewtonStepSolver& backend, QpResult& result) {
  buildHessian(qp, RowTerms::None);
  const Vector& x0 = qp.x0();
  absoluteSystem(qp);
  if (!backend.factorAndSolve(qp, sys_, step_)) return false;
  step_.dx.col(0) = x0;
  rowValues(qp, step_.dx, step_.du, dv_);  // the candidate's rows, checked against the bounds
  const double tol = settings.tol_primal;
  for (Index i = 0; i < m_total_; ++i) {
    if (!std::isfinite(dv_[i])) return false;
    if (mask_l_[i] > 0.0 && dv_[i] < lo_[i] - tol) return false;
    if (mask_u_[i] > 0.0 && dv_[i] > hi_[i] + tol) return false;
  }
  // Every row holds: the candidate becomes the iterate (slacks at their distances to the bounds,
  // bound multipliers zero).
  x_ = step_.dx;
  u_ = step_.du;
  pi_ = step_.dpi;
  nu_ = step_.dnu;
  computeRowValues(qp);
  for (Index i = 0; i < m_total_; ++i) {
    s_l_[i] = mask_l_[i] > 0.0 ? std::max(v_[i] - lo_[i], 0.0) : 1.0;
    s_u_[i] = mask_u_[i] > 0.0 ? std::max(hi_[i] - v_[i], 0.0) : 1.0;
  }
  lam_l_.setZero();
  lam_u_.setZero();
  computeResiduals(qp);
  const Measures m = measure();
  result.iterations = 1;
  result.stationarity_residual = m.stationarity;
  result.primal_residual = m.primal;
  result.duality_gap = m.gap;
  return m.converged(settings);  // the bound multipliers are zero: complementarity holds
}

void InteriorPointEngine::solve(const LtvQp& qp, const QpSettings& settings,
                                NewtonStepSolver& backend, QpResult& result) {
  result.infeasible_row = QpRowId{};
  result.iterations = 0;
  foldCost(qp);
  if (!setBounds(qp, result)) {
    result.status = SolveStatus::Infeasible;
    fillResult(qp, result);
    return;
  }
  result.unconstrained = false;
  result.active_set = false;
  result.discarded_factorisations = 0;
  if (settings.try_unconstrained && try_unconstrained_next_) {
    if (solveUnconstrained(qp, settings, backend, result)) {
      result.status = SolveStatus::Success;
      result.unconstrained = true;
      have_iterate_ = true;
      fillResult(qp, result);
      return;
    }
    result.discarded_factorisations = 1;
  } else if (settings.try_active_set && settings.warm_start && have_iterate_) {
    result.iterations = 0;
    if (solveActiveSet(qp, settings, backend, result)) {
      result.status = SolveStatus::Success;
      result.active_set = true;
      try_unconstrained_next_ = !hasActiveRow();
      fillResult(qp, result);
      return;
    }
    result.discarded_factorisations = result.iterations;
  }
  // The unconstrained check may have replaced the iterate by its candidate (then rejected on
  // its residuals): it is a usable start like a previous solution.
  if (settings.warm_start && have_iterate_) {
    warmStart(qp, settings);
  } else {
    coldStart(qp, settings);
  }
  have_iterate_ = true;
  const int N = d_.N;
  const double tau = settings.step_fraction;
  result.status = SolveStatus::MaxIterations;
  for (int it = 0;; ++it) {
    computeRowValues(qp);
    computeResiduals(qp);
    const Measures meas = measure();
    const double stat = meas.stationarity, prim = meas.primal, gap = meas.gap;
    const double mu = m_active_ > 0 ? gap / m_active_ : 0.0;
    result.iterations = it;
    result.stationarity_residual = stat;
    result.primal_residual = prim;
    result.duality_gap = gap;
    if (!std::isfinite(stat) || !std::isfinite(prim) || !std::isfinite(mu)) {
      result.status = SolveStatus::NumericalError;
      break;
    }
    if (meas.converged(settings)) {
      result.status = SolveStatus::Success;
      break;
    }
    const double t = certificateValue(qp);
    if (t > 0.0) {
      const double rho = std::max(maxAbs(dualx_.rightCols(N)), maxAbs(dualu_));
      if (rho <= settings.tol_infeasibility * t) {
        result.status = SolveStatus::Infeasible;
        locateInfeasibleRow(result);
        break;
      }
    }
    if (it == settings.max_iterations) break;

    // Predictor (affine-scaling) direction, solved with the factorisation.
    buildHessian(qp);
    buildGradient(qp, false, 0.0);
    if (!factorWithRetry(backend, qp, &step_)) {
      result.status = SolveStatus::NumericalError;
      break;
    }
    recoverBoundSteps(qp);
    if (m_active_ > 0) {
      const double alpha_aff = maxStep();
      double gap_aff = 0.0;
      for (Index i = 0; i < m_total_; ++i) {
        gap_aff +=
            mask_l_[i] * (s_l_[i] + alpha_aff * ds_l_[i]) * (lam_l_[i] + alpha_aff * dlam_l_[i]) +
            mask_u_[i] * (s_u_[i] + alpha_aff * ds_u_[i]) * (lam_u_[i] + alpha_aff * dlam_u_[i]);
      }
      const double sigma = std::pow(std::clamp(gap_aff / gap, 0.0, 1.0), 3);
      ds_l_aff_ = ds_l_;
      ds_u_aff_ = ds_u_;
      dlam_l_aff_ = dlam_l_;
      dlam_u_aff_ = dlam_u_;
      // Corrector: centring plus the second-order term of the complementarity.
      buildGradient(qp, true, sigma * mu);
      if (!backend.solve(qp, sys_, step_)) {
        result.status = SolveStatus::NumericalError;
        break;
      }
      recoverBoundSteps(qp);
    }
    const double alpha = m_active_ > 0 ? std::min(1.0, tau * maxStep()) : 1.0;
    x_.rightCols(N) += alpha * step_.dx.rightCols(N);
    u_ += alpha * step_.du;
    pi_ += alpha * step_.dpi;
    nu_ += alpha * step_.dnu;
    s_l_ += alpha * ds_l_;
    s_u_ += alpha * ds_u_;
    lam_l_ += alpha * dlam_l_;
    lam_u_ += alpha * dlam_u_;
  }
  // Only a usable iterate seeds the next warm start (not one that diverged or failed).
  have_iterate_ =
      result.status == SolveStatus::Success || result.status == SolveStatus::MaxIterations;
  try_unconstrained_next_ = !have_iterate_ || !hasActiveRow();
  fillResult(qp, result);
}

}  // namespace octane::solvers
