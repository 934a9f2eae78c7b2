// The same random LTV QPs through Ipopt (via LtvQpNlp, octane's NLP form of any LtvQp) and both
// QP backends; LtvQpNlp's derivatives and names.

#include <gtest/gtest.h>

#include <iostream>

#include "octane/core/error.hpp"
#include "octane/core/nlp.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/qp/ltv_qp_nlp.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"
#include "random_qp.hpp"

namespace octane::solvers {
namespace {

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
      LtvQpNlp nlp(qp);
      const NlpResult c = ipopt.solve(nlp);
      ASSERT_EQ(c.status, SolveStatus::Success) << c.solver_status;
      Matrix x, u;
      nlp.unpack(c.x, x, u);
      const std::string at = "seed " + std::to_string(seed) + " ne " + std::to_string(ne);
      EXPECT_LE((a.u - u).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_LE((a.x - x).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_LE((b.u - u).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_LE((b.x - x).cwiseAbs().maxCoeff(), 1e-6) << at;
      EXPECT_NEAR(a.objective, c.objective + nlp.constant(), 1e-6 * (1 + std::abs(a.objective)))
          << at;
      // Input-bound multipliers: Ipopt's z_upper - z_lower is the solvers' signed multiplier.
      for (int k = 0; k < o.N; ++k) {
        const Vector z =
            c.z_upper.segment(k * (o.nu + o.nx), o.nu) - c.z_lower.segment(k * (o.nu + o.nx), o.nu);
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
    LtvQpNlp nlp(qp);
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

namespace octane::solvers {
namespace {

TEST(LtvQpNlp, DerivativesMatchFiniteDifferencesAndRowsHaveTheQpsNames) {
  testing::RandomQpOptions o;
  o.N = 3;
  o.ne = 1;
  o.nu = 3;
  o.u_bound = 0.5;
  LtvQp qp = testing::randomQp(o);
  qp.state_names = {"p", "v", "w", "z"};
  qp.input_names = {"force", "torque", "lift"};
  qp.row_names = {"row a", "row b"};
  qp.terminal_row_names = {"end"};
  LtvQpNlp nlp(qp);
  const Vector w = Vector::LinSpaced(nlp.n(), -0.3, 0.4);
  const Vector lambda = Vector::LinSpaced(nlp.m(), 1.0, -1.0);
  const DerivativeCheck check = checkDerivatives(nlp, w, lambda);
  EXPECT_TRUE(check.passed) << check.worst;
  EXPECT_EQ(nlp.variableName(0), "u_0[force]");
  EXPECT_EQ(nlp.variableName(3), "x_1[p]");
  EXPECT_EQ(nlp.constraintName(1), "dynamics of state 'v', stage 1");
  EXPECT_EQ(nlp.constraintName(4), "row 'row a', stage 0");
  EXPECT_EQ(nlp.constraintName(nlp.m() - 1), "row 'end', terminal stage 3");
  // The objective at the QP solution is the QP's minus the constant.
  RiccatiIpmSolver riccati(qp.dims());
  QpResult r;
  riccati.solve(qp, r);
  ASSERT_EQ(r.status, SolveStatus::Success);
  Vector w_star(nlp.n());
  for (int k = 0; k < o.N; ++k) {
    w_star.segment(k * (o.nu + o.nx), o.nu) = r.u.col(k);
    w_star.segment(k * (o.nu + o.nx) + o.nu, o.nx) = r.x.col(k + 1);
  }
  EXPECT_NEAR(nlp.objective(w_star) + nlp.constant(), r.objective,
              1e-9 * (1.0 + std::abs(r.objective)));
  Matrix x, u;
  nlp.unpack(w_star, x, u);
  EXPECT_EQ(x.col(0), qp.x0());
  EXPECT_EQ(x.rightCols(o.N), r.x.rightCols(o.N));
  EXPECT_EQ(u, r.u);
}

TEST(LtvQpNlp, ACrossedBoundIsAClearError) {
  testing::RandomQpOptions o;
  LtvQp qp = testing::randomQp(o);
  qp.stage(1).u_lb[0] = 1.0;
  qp.stage(1).u_ub[0] = 0.0;
  EXPECT_THROW(LtvQpNlp nlp(qp), Error);
}

}  // namespace
}  // namespace octane::solvers
