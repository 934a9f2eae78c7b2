// The Hessian of the Lagrangian: exact cost blocks, and the dynamics' and nonlinear constraints'
// curvature by central differences of their exact first derivatives (or left out: Gauss-Newton).
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "octane/core/error.hpp"
#include "shooting_detail.hpp"

namespace octane::formulations {

using namespace shooting_detail;

void MultipleShootingNlp::intervalAdjoint(const VectorCRef& w, const VectorCRef& mu, VectorRef G) {
  if (nq_ == 0) {
    x_work_ = w.head(nx_);
    p_work_ = w.tail(np_);
    flowWithSensitivities(x_work_, p_work_, S_x_work_, S_p_work_);
    G.head(nx_).noalias() = S_x_work_.transpose() * mu;
    G.tail(np_).noalias() = S_p_work_.transpose() * mu;
    return;
  }
  x_work_.head(nx_) = w.head(nx_);
  x_work_.tail(nq_).setZero();
  p_work_ = w.tail(np_);
  flowWithSensitivities(x_work_, p_work_, S_x_work_, S_p_work_);
  G.head(nx_).noalias() = S_x_work_.leftCols(nx_).transpose() * mu;
  G.tail(np_).noalias() = S_p_work_.transpose() * mu;
}

void MultipleShootingNlp::termAdjoint(std::size_t c, const VectorCRef& w, const VectorCRef& mu,
                                      VectorRef G) {
  ConstraintData& d = *constraint_data_[c];
  path_terms_[c].term->calcDiff(w.head(nx_), w.tail(nu_), d);
  G.head(nx_).noalias() = d.gx.transpose() * mu;
  G.tail(nu_).noalias() = d.gu.transpose() * mu;
}

void MultipleShootingNlp::doHessianValues(const VectorCRef& z, double sigma,
                                          const VectorCRef& lambda, VectorRef v) {
  const auto t0 = Clock::now();
  const bool free = free_;
  const bool curvature = settings_.constraint_curvature;
  // The Lagrange terms are part of the objective: their curvature (through the quadrature of the
  // interval maps) is kept in the Gauss-Newton Hessian too.
  const bool interval_curvature = curvature || has_lagrange_;
  // Gauss-Newton: no term of a constraint is differentiated, and the interval maps add nothing
  // (the T row included).
  const std::size_t curved_terms = curvature ? path_terms_.size() : 0;
  if (!interval_curvature) H_block_.setZero();
  const int nw = nx_ + np_;
  double tt = 0.0;                     // (T, T) entry, summed over intervals
  if (npf_ > 0) H_globals_.setZero();  // ([T,] p) block, summed over intervals
  int pos = 0;
  // Central differences of w -> G(w), symmetrised: the Hessian of mu^T Phi (or mu^T g).
  auto differentiate = [&](auto&& adjoint, int size, const VectorCRef& w0, const VectorCRef& mu,
                           MatrixRef H) {
    for (int j = 0; j < size; ++j) {
      const double h = settings_.hessian_step * std::max(1.0, std::abs(w0[j]));
      w_work_.head(size) = w0;
      w_work_[j] = w0[j] + h;
      adjoint(w_work_.head(size), mu, G_plus_.head(size));
      w_work_[j] = w0[j] - h;
      adjoint(w_work_.head(size), mu, G_minus_.head(size));
      H.col(j) = (G_plus_.head(size) - G_minus_.head(size)) / (2.0 * h);
    }
    for (int j = 0; j < size; ++j) {
      for (int i = j + 1; i < size; ++i) H(i, j) = H(j, i) = 0.5 * (H(i, j) + H(j, i));
    }
  };
  Vector& w0 = w0_work_;
  Matrix& B = H_node_;
  // Position of T (or of the first free parameter) in w = (x_k, u_k [, u_{k+1}] [, T] [, p]).
  const int wT = node_vars_ + (linear_ ? nu_ : 0);
  if (linear_) {
    carry_uu_.setZero();
    carry_globals_.setZero();
  }
  for (int k = 0; k < N_; ++k) {
    const int v0 = stateIndex(k);
    // Costs, exact.
    ocp_->stageCost().calcDiff(z.segment(v0, nx_), z.segment(inputIndex(k), nu_), x_ref_.col(k),
                               u_ref_.col(k), *stage_data_);
    B.setZero();
    B.topLeftCorner(nx_, nx_) = sigma * stage_data_->lxx;
    B.bottomRightCorner(nu_, nu_) = sigma * stage_data_->luu;
    B.bottomLeftCorner(nu_, nx_) = sigma * stage_data_->lux;
    B.topRightCorner(nx_, nu_) = sigma * stage_data_->lux.transpose();
    // Nonlinear path constraints.
    for (std::size_t c = 0; c < curved_terms; ++c) {
      const PathTerm& t = path_terms_[c];
      if (t.terminal || t.term->kind() != ConstraintKind::Nonlinear) continue;
      const VectorCRef mu = lambda.segment(k * node_rows_ + t.row, t.term->ng());
      differentiate(
          [&](const VectorCRef& w, const VectorCRef& m, VectorRef G) { termAdjoint(c, w, m, G); },
          node_vars_, z.segment(v0, node_vars_), mu, H_term_);
      B += H_term_;
    }
    // Continuity: g = x_{k+1} - Phi(w), so the multipliers enter with a minus sign.
    if (interval_curvature) {
      w0.head(node_vars_) = z.segment(v0, node_vars_);
      if (linear_) w0.segment(node_vars_, nu_) = z.segment(inputIndex(k + 1), nu_);
      if (free) w0[wT] = z[finalTimeIndex()];
      for (int i = 0; i < npf_; ++i) w0[wT + (free ? 1 : 0) + i] = z[parameterIndex(i)];
      if (curvature) {
        mu_work_.head(nx_) = -lambda.segment(k * node_rows_ + path_rows_, nx_);
      } else {
        mu_work_.head(nx_).setZero();
      }
      if (has_lagrange_) mu_work_[nx_] = sigma;
      if (integral_rows_ > 0) {
        if (curvature) {
          mu_work_.tail(integral_rows_) = lambda.segment(integral_row0_, integral_rows_);
        } else {
          mu_work_.tail(integral_rows_).setZero();
        }
      }
      differentiate(
          [&](const VectorCRef& w, const VectorCRef& m, VectorRef G) { intervalAdjoint(w, m, G); },
          nw, w0, mu_work_, H_block_);
      B += H_block_.topLeftCorner(node_vars_, node_vars_);
    }
    // Piecewise-linear inputs: interval k - 1 ended with u_k, so its (u_k, u_k) block and its
    // T and parameter rows at u_k belong to this node.
    if (linear_) B.bottomRightCorner(nu_, nu_) += carry_uu_;
    for (int j = 0; j < node_vars_; ++j) {
      for (int i = j; i < node_vars_; ++i) v[pos++] = B(i, j);
    }
    if (linear_) {
      for (int j = 0; j < node_vars_; ++j) {
        for (int i = 0; i < nu_; ++i) v[pos++] = H_block_(node_vars_ + i, j);
      }
    }
    auto carried = [&](int g, int j) {
      return linear_ && j >= nx_ ? carry_globals_(g, j - nx_) : 0.0;
    };
    if (free) {
      for (int j = 0; j < node_vars_; ++j) v[pos++] = H_block_(wT, j) + carried(0, j);
      tt += H_block_(wT, wT);
    }
    const int p0 = wT + (free ? 1 : 0);
    for (int i = 0; i < npf_; ++i) {
      for (int j = 0; j < node_vars_; ++j)
        v[pos++] = H_block_(p0 + i, j) + carried((free ? 1 : 0) + i, j);
    }
    if (npf_ > 0) H_globals_ += H_block_.bottomRightCorner(nw - wT, nw - wT);
    if (linear_) {
      carry_uu_ = H_block_.block(node_vars_, node_vars_, nu_, nu_);
      carry_globals_ = H_block_.block(wT, node_vars_, nw - wT, nu_);
    }
  }
  ocp_->terminalCost().calcDiff(z.segment(stateIndex(N_), nx_), zero_u_, x_ref_.col(N_), zero_u_,
                                *terminal_data_);
  Matrix& BN = H_final_;
  BN = sigma * terminal_data_->lxx;
  for (std::size_t c = 0; c < curved_terms; ++c) {
    const PathTerm& t = path_terms_[c];
    if (!t.terminal || t.term->kind() != ConstraintKind::Nonlinear) continue;
    const VectorCRef mu = lambda.segment(t.row, t.term->ng());
    w0.head(nx_) = z.segment(stateIndex(N_), nx_);
    w0.segment(nx_, nu_).setZero();
    differentiate(
        [&](const VectorCRef& w, const VectorCRef& m, VectorRef G) { termAdjoint(c, w, m, G); },
        node_vars_, w0.head(node_vars_), mu, H_term_);
    BN += H_term_.topLeftCorner(nx_, nx_);
  }
  if (has_mayer_) {
    mayerPoint(z);
    ocp_->mayerCost().calcDiff(mayer_w_, zero_none_, mayer_ref_, zero_none_, *mayer_data_);
    BN += sigma * mayer_data_->lxx.topLeftCorner(nx_, nx_);
    if (free) tt += sigma * mayer_data_->lxx(nx_, nx_);
  }
  for (int j = 0; j < nx_; ++j) {
    for (int i = j; i < nx_; ++i) v[pos++] = BN(i, j);
  }
  if (linear_) {
    for (int j = 0; j < nu_; ++j) {
      for (int i = j; i < nu_; ++i) v[pos++] = carry_uu_(i, j);
    }
    if (free) {
      for (int j = 0; j < nu_; ++j) v[pos++] = carry_globals_(0, j);
    }
    for (int q = 0; q < npf_; ++q) {
      for (int j = 0; j < nu_; ++j) v[pos++] = carry_globals_((free ? 1 : 0) + q, j);
    }
  }
  if (free && has_mayer_) {
    for (int j = 0; j < nx_; ++j) v[pos++] = sigma * mayer_data_->lxx(nx_, j);
  }
  if (free) v[pos++] = tt;
  {
    const int p0 = free ? 1 : 0;
    for (int i = 0; i < npf_; ++i) {
      if (free) v[pos++] = H_globals_(p0 + i, 0);
      for (int r = 0; r <= i; ++r) v[pos++] = H_globals_(p0 + i, p0 + r);
    }
  }
  addIntegrationTime(secondsSince(t0), true);
}

}  // namespace octane::formulations
