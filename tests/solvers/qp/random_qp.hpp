#pragma once
// Random LTV QPs and an independent KKT check, shared by the QP backend tests.

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "octane/solvers/qp/interior_point.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"
#include "octane/solvers/qp/qp_solver.hpp"

namespace octane::testing {

struct RandomQpOptions {
  int N = 8, nx = 4, nu = 2, nz = 2, ng = 2, ne = 0, ng_terminal = 1;
  bool state_bounds = true;
  double u_bound = 0.4;
  unsigned seed = 1;
};

inline solvers::LtvQpDimensions randomDims(const RandomQpOptions& o) {
  solvers::LtvQpDimensions d;
  d.N = o.N;
  d.nx = o.nx;
  d.nu = o.nu;
  d.nz = o.nz;
  d.ng = o.ng;
  d.ne = o.ne;
  d.ng_terminal = o.ng_terminal;
  d.state_bounds = o.state_bounds;
  return d;
}

// Stable-ish LTV dynamics, strictly convex stage costs, bounds that are active at the optimum for
// most seeds while the problem stays feasible.
inline solvers::LtvQp randomQp(const RandomQpOptions& o) {
  std::mt19937 gen(o.seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) {
    return Matrix(Matrix::NullaryExpr(r, c, [&] { return U(gen); }));
  };
  const int n = o.nx + o.nu;
  solvers::LtvQp qp(randomDims(o));
  for (int k = 0; k < o.N; ++k) {
    solvers::LtvQpStage& s = qp.stage(k);
    s.A = Matrix::Identity(o.nx, o.nx) + 0.15 * rnd(o.nx, o.nx);
    s.B = 0.5 * rnd(o.nx, o.nu);
    s.c = 0.05 * rnd(o.nx, 1);
    const Matrix L = rnd(n, n);
    const Matrix H = L * L.transpose() / n + 0.1 * Matrix::Identity(n, n);
    s.Q = H.topLeftCorner(o.nx, o.nx);
    s.S = H.bottomLeftCorner(o.nu, o.nx);
    s.R = H.bottomRightCorner(o.nu, o.nu);
    s.q = 0.3 * rnd(o.nx, 1);
    s.r = 0.3 * rnd(o.nu, 1);
    s.Cz = rnd(o.nz, o.nx);
    s.Dz = rnd(o.nz, o.nu);
    s.ez = 0.1 * rnd(o.nz, 1);
    s.z_ref = rnd(o.nz, 1);
    const Matrix Wl = rnd(o.nz, o.nz);
    s.W = Wl * Wl.transpose();
    s.u_lb.setConstant(-o.u_bound);
    s.u_ub.setConstant(o.u_bound);
    if (o.nu > 1) s.u_lb[1] = -std::numeric_limits<double>::infinity();  // one-sided row
    if (o.state_bounds) {
      s.x_lb.setConstant(-1.5);
      s.x_ub.setConstant(1.5);
    }
    s.G = 0.5 * rnd(o.ng, o.nx);
    s.H = 0.5 * rnd(o.ng, o.nu);
    s.d_lo.setConstant(-1.0);
    s.d_hi.setConstant(1.0);
    s.E = 0.3 * rnd(o.ne, o.nx);
    s.F = rnd(o.ne, o.nu) + Matrix::Identity(o.ne, o.nu);
    s.f = 0.05 * rnd(o.ne, 1);
  }
  const Matrix LN = rnd(o.nx, o.nx);
  qp.terminal().Q = LN * LN.transpose() + Matrix::Identity(o.nx, o.nx);
  qp.terminal().q = 0.3 * rnd(o.nx, 1);
  if (o.state_bounds) {
    qp.terminal().x_lb.setConstant(-1.0);
    qp.terminal().x_ub.setConstant(1.0);
  }
  qp.terminal().G = rnd(o.ng_terminal, o.nx);
  qp.terminal().d_lo.setConstant(-0.5);
  qp.terminal().d_hi.setConstant(0.5);
  qp.x0() = 0.8 * rnd(o.nx, 1);
  return qp;
}

// Multiplies every bound and row limit by factor (> 1 loosens them: a large factor leaves every
// row inactive at the optimum).
inline void scaleBounds(solvers::LtvQp& qp, double factor) {
  for (int k = 0; k < qp.dims().N; ++k) {
    solvers::LtvQpStage& s = qp.stage(k);
    for (Vector* v : {&s.u_lb, &s.u_ub, &s.x_lb, &s.x_ub, &s.d_lo, &s.d_hi}) *v *= factor;
  }
  solvers::LtvQpTerminal& t = qp.terminal();
  for (Vector* v : {&t.x_lb, &t.x_ub, &t.d_lo, &t.d_hi}) *v *= factor;
}

struct KktError {
  double stationarity = 0.0, primal = 0.0, complementarity = 0.0, sign = 0.0;
};

// KKT conditions of result for qp, computed from the problem data alone (independent of the
// solvers' internal bookkeeping). Multipliers are signed: > 0 on an active upper side.
inline KktError kktError(const solvers::LtvQp& qp, const solvers::QpResult& r) {
  const auto& d = qp.dims();
  KktError e;
  auto bound = [&](double v, double lo, double hi, double y) {
    e.primal = std::max({e.primal, lo - v, v - hi});
    if (y > 0) e.complementarity = std::max(e.complementarity, y * std::abs(hi - v));
    if (y < 0) e.complementarity = std::max(e.complementarity, -y * std::abs(v - lo));
    if (y > 0 && !std::isfinite(hi)) e.sign = std::max(e.sign, y);
    if (y < 0 && !std::isfinite(lo)) e.sign = std::max(e.sign, -y);
  };
  e.primal = (r.x.col(0) - qp.x0()).cwiseAbs().maxCoeff();
  for (int k = 0; k <= d.N; ++k) {
    const Vector x = r.x.col(k);
    Vector gx = Vector::Zero(d.nx);
    if (k < d.N) {
      const auto& s = qp.stage(k);
      const Vector u = r.u.col(k);
      const Vector z = s.Cz * x + s.Dz * u + s.ez - s.z_ref;
      gx = s.Q * x + s.S.transpose() * u + s.q + s.Cz.transpose() * s.W * z +
           s.A.transpose() * r.costate.col(k) + s.E.transpose() * r.eq_multiplier.col(k) +
           s.G.transpose() * r.row_multiplier.col(k);
      Vector gu = s.S * x + s.R * u + s.r + s.Dz.transpose() * s.W * z +
                  s.B.transpose() * r.costate.col(k) + s.F.transpose() * r.eq_multiplier.col(k) +
                  r.input_multiplier.col(k) + s.H.transpose() * r.row_multiplier.col(k);
      e.stationarity = std::max(e.stationarity, gu.cwiseAbs().maxCoeff());
      e.primal =
          std::max(e.primal, (s.A * x + s.B * u + s.c - r.x.col(k + 1)).cwiseAbs().maxCoeff());
      if (d.ne > 0) e.primal = std::max(e.primal, (s.E * x + s.F * u - s.f).cwiseAbs().maxCoeff());
      for (int i = 0; i < d.nu; ++i) bound(u[i], s.u_lb[i], s.u_ub[i], r.input_multiplier(i, k));
      const Vector g = s.G * x + s.H * u;
      for (int i = 0; i < d.ng; ++i) bound(g[i], s.d_lo[i], s.d_hi[i], r.row_multiplier(i, k));
      if (d.state_bounds && k > 0) {
        for (int i = 0; i < d.nx; ++i) bound(x[i], s.x_lb[i], s.x_ub[i], r.state_multiplier(i, k));
      }
    } else {
      const auto& t = qp.terminal();
      gx = t.Q * x + t.q + t.G.transpose() * r.terminal_row_multiplier;
      const Vector g = t.G * x;
      for (int i = 0; i < d.ng_terminal; ++i) {
        bound(g[i], t.d_lo[i], t.d_hi[i], r.terminal_row_multiplier[i]);
      }
      if (d.state_bounds) {
        for (int i = 0; i < d.nx; ++i) bound(x[i], t.x_lb[i], t.x_ub[i], r.state_multiplier(i, k));
      }
    }
    if (k == 0) continue;  // x_0 is fixed: no stationarity condition
    gx -= r.costate.col(k - 1);
    if (d.state_bounds) gx += r.state_multiplier.col(k);
    e.stationarity = std::max(e.stationarity, gx.cwiseAbs().maxCoeff());
  }
  return e;
}

// A Newton system for the stages of a QP of dimensions d: positive definite stage blocks, positive
// diagonals dxx and duu (barrier terms), random right-hand sides. With singular_terminal the
// terminal block and its diagonal are zero (P_N singular: the Riccati backend's classic form).
inline solvers::NewtonSystem randomNewtonSystem(const solvers::LtvQpDimensions& d, unsigned seed,
                                                bool singular_terminal = false) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) {
    return Matrix(Matrix::NullaryExpr(r, c, [&] { return U(gen); }));
  };
  solvers::NewtonSystem sys(d);
  for (int k = 0; k <= d.N; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const Matrix L = rnd(d.nx + d.nu, d.nx + d.nu);
    const Matrix H = L * L.transpose() + 0.1 * Matrix::Identity(d.nx + d.nu, d.nx + d.nu);
    sys.Hxx[kk] = H.topLeftCorner(d.nx, d.nx);
    sys.dxx.col(k) = rnd(d.nx, 1).cwiseAbs() * 10.0;
    if (k < d.N) {
      sys.Hux[kk] = H.bottomLeftCorner(d.nu, d.nx);
      sys.Huu[kk] = H.bottomRightCorner(d.nu, d.nu);
      sys.duu.col(k) = rnd(d.nu, 1).cwiseAbs() * 10.0;
    }
  }
  if (singular_terminal) {
    sys.Hxx.back().setZero();
    sys.dxx.col(d.N).setZero();
  }
  sys.gx = rnd(d.nx, d.N + 1);
  sys.gu = rnd(d.nu, d.N);
  sys.c = rnd(d.nx, d.N);
  sys.f = rnd(d.ne, d.N);
  return sys;
}

// The same system with its diagonals added to the blocks (dxx, duu zero).
inline solvers::NewtonSystem withDiagonalsFolded(solvers::NewtonSystem sys) {
  for (std::size_t k = 0; k < sys.Hxx.size(); ++k) {
    sys.Hxx[k].diagonal() += sys.dxx.col(static_cast<Eigen::Index>(k));
  }
  for (std::size_t k = 0; k < sys.Huu.size(); ++k) {
    sys.Huu[k].diagonal() += sys.duu.col(static_cast<Eigen::Index>(k));
  }
  sys.dxx.setZero();
  sys.duu.setZero();
  return sys;
}

}  // namespace octane::testing
