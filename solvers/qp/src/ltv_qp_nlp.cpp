#include "octane/solvers/qp/ltv_qp_nlp.hpp"

#include <algorithm>
#include <limits>

namespace octane::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

int rowCount(const LtvQp& qp) {
  qp.validate();  // before anything is sized from it
  const LtvQpDimensions& d = qp.dims();
  return d.N * (d.nx + d.ng + d.ne) + d.ng_terminal;
}

std::string named(const std::vector<std::string>& names, int i) {
  return i < static_cast<int>(names.size()) && !names[static_cast<std::size_t>(i)].empty()
             ? names[static_cast<std::size_t>(i)]
             : std::to_string(i);
}

}  // namespace

LtvQpNlp::LtvQpNlp(const LtvQp& qp)
    : NlpProblem("ltv qp", qp.dims().N * (qp.dims().nu + qp.dims().nx), rowCount(qp)), qp_(qp) {
  const LtvQpDimensions& d = qp.dims();
  const int n = this->n(), m = this->m(), nx = d.nx, nu = d.nu;
  H_ = Matrix::Zero(n, n);
  g_ = Vector::Zero(n);
  J_ = Matrix::Zero(m, n);
  Vector lo = Vector::Zero(m), hi = Vector::Zero(m);
  Vector xlo = Vector::Constant(n, -kInf), xhi = Vector::Constant(n, kInf);
  const Vector& x0 = qp.x0();
  int row = 0;
  for (int k = 0; k < d.N; ++k) {
    const LtvQpStage& s = qp.stage(k);
    const int iu = k * (nu + nx), ix = iu - nx;  // x_k's index (k >= 1)
    const Vector zoff = s.ez - s.z_ref;
    const Matrix Qt = s.Q + s.Cz.transpose() * s.W * s.Cz;
    const Matrix St = s.S + s.Dz.transpose() * s.W * s.Cz;
    const Matrix Rt = s.R + s.Dz.transpose() * s.W * s.Dz;
    const Vector qt = s.q + s.Cz.transpose() * s.W * zoff;
    const Vector rt = s.r + s.Dz.transpose() * s.W * zoff;
    constant_ += 0.5 * zoff.dot(s.W * zoff);
    H_.block(iu, iu, nu, nu) += Rt;
    g_.segment(iu, nu) += rt;
    if (k == 0) {
      g_.segment(iu, nu) += St * x0;
      constant_ += 0.5 * x0.dot(Qt * x0) + qt.dot(x0);
    } else {
      H_.block(ix, ix, nx, nx) += Qt;
      H_.block(iu, ix, nu, nx) += St;
      H_.block(ix, iu, nx, nu) += St.transpose();
      g_.segment(ix, nx) += qt;
    }
    xlo.segment(iu, nu) = s.u_lb;
    xhi.segment(iu, nu) = s.u_ub;
    if (d.state_bounds && k > 0) {
      xlo.segment(ix, nx) = s.x_lb;
      xhi.segment(ix, nx) = s.x_ub;
    }
    const int ixn = iu + nu;
    // x_{k+1} - A x_k - B u_k = c_k
    J_.block(row, ixn, nx, nx) = Matrix::Identity(nx, nx);
    J_.block(row, iu, nx, nu) = -s.B;
    Vector rhs = s.c;
    if (k == 0) {
      rhs += s.A * x0;
    } else {
      J_.block(row, ix, nx, nx) = -s.A;
    }
    lo.segment(row, nx) = rhs;
    hi.segment(row, nx) = rhs;
    row += nx;
    // d_lo <= G x_k + H u_k <= d_hi
    J_.block(row, iu, d.ng, nu) = s.H;
    Vector shift = Vector::Zero(d.ng);
    if (k == 0) {
      shift = s.G * x0;
    } else {
      J_.block(row, ix, d.ng, nx) = s.G;
    }
    lo.segment(row, d.ng) = s.d_lo - shift;
    hi.segment(row, d.ng) = s.d_hi - shift;
    row += d.ng;
    // E x_k + F u_k = f
    J_.block(row, iu, d.ne, nu) = s.F;
    Vector eshift = Vector::Zero(d.ne);
    if (k == 0) {
      eshift = s.E * x0;
    } else {
      J_.block(row, ix, d.ne, nx) = s.E;
    }
    lo.segment(row, d.ne) = s.f - eshift;
    hi.segment(row, d.ne) = s.f - eshift;
    row += d.ne;
  }
  const int ixN = n - nx;
  H_.block(ixN, ixN, nx, nx) += qp.terminal().Q;
  g_.segment(ixN, nx) += qp.terminal().q;
  if (d.state_bounds) {
    xlo.segment(ixN, nx) = qp.terminal().x_lb;
    xhi.segment(ixN, nx) = qp.terminal().x_ub;
  }
  J_.block(row, ixN, d.ng_terminal, nx) = qp.terminal().G;
  lo.segment(row, d.ng_terminal) = qp.terminal().d_lo;
  hi.segment(row, d.ng_terminal) = qp.terminal().d_hi;
  // A crossed pair (lower > upper) is an NLP error (octane::Error naming it): such a QP is
  // infeasible by its data alone, which the QP backends report as Infeasible.
  setVariableBounds(xlo, xhi);
  setConstraintBounds(lo, hi);
  SparsityPattern jac, hess;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      if (J_(i, j) != 0.0) jac.add(i, j);
    }
    for (int i = j; i < n; ++i) {
      if (H_(i, j) != 0.0) hess.add(i, j);
    }
  }
  setJacobianPattern(jac);
  setHessianPattern(hess);
  setInitialGuess(Vector::Zero(n).cwiseMax(variableLower()).cwiseMin(variableUpper()));
}

void LtvQpNlp::unpack(const VectorCRef& w, Matrix& x, Matrix& u) const {
  const LtvQpDimensions& d = qp_.dims();
  const int nx = d.nx, nu = d.nu;
  x.resize(nx, d.N + 1);
  u.resize(nu, d.N);
  x.col(0) = qp_.x0();
  for (int k = 0; k < d.N; ++k) {
    u.col(k) = w.segment(k * (nu + nx), nu);
    x.col(k + 1) = w.segment(k * (nu + nx) + nu, nx);
  }
}

double LtvQpNlp::doObjective(const VectorCRef& w) { return 0.5 * w.dot(H_ * w) + g_.dot(w); }

void LtvQpNlp::doGradient(const VectorCRef& w, VectorRef grad) {
  grad.noalias() = H_ * w;
  grad += g_;
}

void LtvQpNlp::doConstraints(const VectorCRef& w, VectorRef g) { g.noalias() = J_ * w; }

void LtvQpNlp::doJacobianValues(const VectorCRef&, VectorRef values) {
  const auto& p = jacobianPattern();
  for (int t = 0; t < p.nnz(); ++t) {
    values[t] = J_(p.rows[static_cast<std::size_t>(t)], p.cols[static_cast<std::size_t>(t)]);
  }
}

void LtvQpNlp::doHessianValues(const VectorCRef&, double sigma, const VectorCRef&,
                               VectorRef values) {
  const auto& p = hessianPattern();
  for (int t = 0; t < p.nnz(); ++t) {
    values[t] =
        sigma * H_(p.rows[static_cast<std::size_t>(t)], p.cols[static_cast<std::size_t>(t)]);
  }
}

std::string LtvQpNlp::doVariableName(int i) const {
  const LtvQpDimensions& d = qp_.dims();
  const int k = i / (d.nu + d.nx), r = i % (d.nu + d.nx);
  if (r < d.nu) return "u_" + std::to_string(k) + "[" + named(qp_.input_names, r) + "]";
  return "x_" + std::to_string(k + 1) + "[" + named(qp_.state_names, r - d.nu) + "]";
}

std::string LtvQpNlp::doConstraintName(int i) const {
  const LtvQpDimensions& d = qp_.dims();
  const int per_stage = d.nx + d.ng + d.ne;
  // rowName says which side of a two-sided row; a whole NLP row has both.
  auto bothSides = [](std::string s) {
    const auto at = s.find(" lower bound");
    if (at != std::string::npos) s.erase(at, 12);
    return s;
  };
  if (i >= d.N * per_stage) {
    return bothSides(qp_.rowName({QpRowId::Kind::General, d.N, i - d.N * per_stage, false}));
  }
  const int k = i / per_stage, r = i % per_stage;
  if (r < d.nx) return qp_.rowName({QpRowId::Kind::Dynamics, k + 1, r, false});
  if (r < d.nx + d.ng) return bothSides(qp_.rowName({QpRowId::Kind::General, k, r - d.nx, false}));
  return qp_.rowName({QpRowId::Kind::Equality, k, r - d.nx - d.ng, false});
}

}  // namespace octane::solvers
