// The same random LTV QPs through Ipopt (via octane's NLP interface) and both QP backends.

#include <gtest/gtest.h>

#include <iostream>

#include "octane/core/nlp.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"
#include "random_qp.hpp"

namespace octane::solvers {
namespace {

// An LtvQp written out densely as an NLP over w = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N]
// (x_0 = x0 is substituted). Built independently of the QP solvers' internals.
class LtvQpAsNlp final : public NlpProblem {
 public:
  explicit LtvQpAsNlp(const LtvQp& qp)
      : NlpProblem("ltv qp", qp.dims().N * (qp.dims().nu + qp.dims().nx), rows(qp.dims())),
        d_(qp.dims()) {
    const int n = this->n(), m = this->m(), nx = d_.nx, nu = d_.nu;
    H_ = Matrix::Zero(n, n);
    g_ = Vector::Zero(n);
    J_ = Matrix::Zero(m, n);
    Vector lo = Vector::Zero(m), hi = Vector::Zero(m);
    Vector xlo = Vector::Zero(n), xhi = Vector::Zero(n);
    const Vector& x0 = qp.x0();
    int row = 0;
    for (int k = 0; k < d_.N; ++k) {
      const LtvQpStage& s = qp.stage(k);
      const int iu = k * (nu + nx), ix = iu - nx;  // x_k index (k >= 1)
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
      const int ixn = iu + nu;
      if (d_.state_bounds && k > 0) {
        xlo.segment(ix, nx) = s.x_lb;
        xhi.segment(ix, nx) = s.x_ub;
      } else if (k > 0) {
        xlo.segment(ix, nx).setConstant(-kInf);
        xhi.segment(ix, nx).setConstant(kInf);
      }
      // x_{k+1} - A x_k - B u_k = c_k
      J_.block(row, ixn, nx, nx) = Matrix::Identity(nx, nx);
      J_.block(row, iu, nx, nu) = -s.B;
      Vector rhs = s.c;
      if (k == 0) rhs += s.A * x0; else J_.block(row, ix, nx, nx) = -s.A;
      lo.segment(row, nx) = rhs;
      hi.segment(row, nx) = rhs;
      row += nx;
      // d_lo <= G x_k + H u_k <= d_hi
      J_.block(row, iu, d_.ng, nu) = s.H;
      Vector shift = Vector::Zero(d_.ng);
      if (k == 0) shift = s.G * x0; else J_.block(row, ix, d_.ng, nx) = s.G;
      lo.segment(row, d_.ng) = s.d_lo - shift;
      hi.segment(row, d_.ng) = s.d_hi - shift;
      row += d_.ng;
      // E x_k + F u_k = f
      J_.block(row, iu, d_.ne, nu) = s.F;
      Vector eshift = Vector::Zero(d_.ne);
      if (k == 0) eshift = s.E * x0; else J_.block(row, ix, d_.ne, nx) = s.E;
      lo.segment(row, d_.ne) = s.f - eshift;
      hi.segment(row, d_.ne) = s.f - eshift;
      row += d_.ne;
    }
    const int ixN = n - nx;
    H_.block(ixN, ixN, nx, nx) += qp.terminal().Q;
    g_.segment(ixN, nx) += qp.terminal().q;
    if (d_.state_bounds) {
      xlo.segment(ixN, nx) = qp.terminal().x_lb;
      xhi.segment(ixN, nx) = qp.terminal().x_ub;
    } else {
      xlo.segment(ixN, nx).setConstant(-kInf);
      xhi.segment(ixN, nx).setConstant(kInf);
    }
    J_.block(row, ixN, d_.ng_terminal, nx) = qp.terminal().G;
    lo.segment(row, d_.ng_terminal) = qp.terminal().d_lo;
    hi.segment(row, d_.ng_terminal) = qp.terminal().d_hi;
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
  }

  // Splits w back into the solver's layout.
  void unpack(const Vector& w, const Vector& x0, Matrix& x, Matrix& u) const {
    const int nx = d_.nx, nu = d_.nu;
    x.resize(nx, d_.N + 1);
    u.resize(nu, d_.N);
    x.col(0) = x0;
    for (int k = 0; k < d_.N; ++k) {
      u.col(k) = w.segment(k * (nu + nx), nu);
      x.col(k + 1) = w.segment(k * (nu + nx) + nu, nx);
    }
  }
  double constant() const { return constant_; }

 protected:
  double doObjective(const VectorCRef& w) override { return 0.5 * w.dot(H_ * w) + g_.dot(w); }
  void doGradient(const VectorCRef& w, VectorRef grad) override { grad = H_ * w + g_; }
  void doConstraints(const VectorCRef& w, VectorRef g) override { g = J_ * w; }
  void doJacobianValues(const VectorCRef&, VectorRef values) override {
    const auto& p = jacobianPattern();
    for (int t = 0; t < p.nnz(); ++t) values[t] = J_(p.rows[t], p.cols[t]);
  }
  void doHessianValues(const VectorCRef&, double sigma, const VectorCRef&,
                       VectorRef values) override {
    const auto& p = hessianPattern();
    for (int t = 0; t < p.nnz(); ++t) values[t] = sigma * H_(p.rows[t], p.cols[t]);
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static int rows(const LtvQpDimensions& d) { return d.N * (d.nx + d.ng + d.ne) + d.ng_terminal; }
  LtvQpDimensions d_;
  Matrix H_, J_;
  Vector g_;
  double constant_ = 0.0;
};

TEST(QpIpoptAgreement, RiccatiSparseKktAndIpoptAgreeOnRandomConstrainedQps) {
  IpoptSettings ipopt_settings;
  ipopt_settings.tolerance = 1e-11;
  ipopt_settings.constraint_tolerance = 1e-11;
  ipopt_settings.hessian = IpoptHessian::Exact;
  IpoptSolver ipopt(ipopt_settings);
  int active = 0;
  for (int ne : {0, 1}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      testing::RandomQpOptions o;
      o.seed = seed;
      o.nu = 3;
      o.ne = ne;
      o.u_bound = 0.5;
      const LtvQp qp = testing::randomQp(o);
      RiccatiIpmSolver riccati(qp.dims());
      SparseKktIpmSolver sparse(qp.dims());
      QpResult a, b;
      riccati.solve(qp, a);
      sparse.solve(qp, b);
      ASSERT_EQ(a.status, SolveStatus::Success);
      ASSERT_EQ(b.status, SolveStatus::Success);
      LtvQpAsNlp nlp(qp);
      const NlpResult c = ipopt.solve(nlp);
      ASSERT_EQ(c.status, SolveStatus::Success) << c.solver_status;
      Matrix x, u;
      nlp.unpack(c.x, qp.x0(), x, u);
      const std::string at = "seed " + std::to_string(seed) + " ne " + std::to_string(ne);
      EXPECT_LE((a.u - u).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_LE((a.x - x).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_LE((b.u - u).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_LE((b.x - x).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_NEAR(a.objective, c.objective + nlp.constant(), 1e-6 * (1 + std::abs(a.objective)))
          << at;
      // Input-bound multipliers: Ipopt's z_upper - z_lower is the solvers' signed multiplier.
      for (int k = 0; k < o.N; ++k) {
        const Vector z = c.z_upper.segment(k * (o.nu + o.nx), o.nu) -
                         c.z_lower.segment(k * (o.nu + o.nx), o.nu);
        EXPECT_LE((a.input_multiplier.col(k) - z).cwiseAbs().maxCoeff(), 1e-6) << at;
        active += static_cast<int>((z.array().abs() > 1e-6).count());
      }
    }
  }
  EXPECT_GT(active, 10);
}

}  // namespace
}  // namespace octane::solvers

namespace octane::solvers {
namespace {

// Pure state equalities x_k[0] - 0.5 x_k[1] = 0.05 with inputs bounded by 3: the IPM's Farkas
// certificate and Ipopt must agree on whether that is feasible.
TEST(QpIpoptAgreement, InfeasibilityVerdictMatchesIpopt) {
  IpoptSettings ipopt_settings;
  ipopt_settings.hessian = IpoptHessian::Exact;
  IpoptSolver ipopt(ipopt_settings);
  for (double u_bound : {3.0, 50.0}) {
    testing::RandomQpOptions o;
    o.ne = 1;
    o.state_bounds = false;
    o.ng = 0;
    o.ng_terminal = 0;
    o.u_bound = u_bound;
    LtvQp qp = testing::randomQp(o);
    for (int k = 0; k < o.N; ++k) {
      LtvQpStage& s = qp.stage(k);
      s.F.setZero();
      s.E.setZero();
      s.f.setZero();
      if (k > 0) {
        s.E(0, 0) = 1.0;
        s.E(0, 1) = -0.5;
        s.f[0] = 0.05;
      }
    }
    SparseKktIpmSolver sparse(qp.dims());
    QpResult r;
    sparse.solve(qp, r);
    LtvQpAsNlp nlp(qp);
    const NlpResult c = ipopt.solve(nlp);
    std::cout << "[ verdict ] |u| <= " << u_bound << ": sparse-KKT IPM " << toString(r.status)
              << ", Ipopt " << c.solver_status << "\n";
    const SolveStatus expected = u_bound < 10 ? SolveStatus::Infeasible : SolveStatus::Success;
    EXPECT_EQ(r.status, expected) << "u_bound " << u_bound;
    EXPECT_EQ(c.status, expected) << "u_bound " << u_bound;
  }
}

}  // namespace
}  // namespace octane::solvers
