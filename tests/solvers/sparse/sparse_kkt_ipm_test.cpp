#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include "../qp/random_qp.hpp"
#include "octane/core/error.hpp"
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane::solvers {
namespace {

using testing::kktError;
using testing::randomQp;
using testing::RandomQpOptions;

double maxDiff(const Matrix& a, const Matrix& b) {
  return a.size() == 0 ? 0.0 : (a - b).cwiseAbs().maxCoeff();
}

// NewtonSystem's diagonals enter the KKT matrix as if added to the blocks, and the step agrees
// with the Riccati backend's on the same system.
TEST(SparseKktIpm, DiagonalsEnterLikeTheBlocksAndTheStepMatchesRiccati) {
  for (int ne : {0, 1}) {
    RandomQpOptions o;
    o.ne = ne;
    o.seed = 5;
    const LtvQp qp = randomQp(o);
    const NewtonSystem sys = testing::randomNewtonSystem(qp.dims(), 13);
    const NewtonSystem folded = testing::withDiagonalsFolded(sys);
    SparseKktNewtonSolver sparse(qp.dims(), 1e-9, 3);
    RiccatiNewtonSolver riccati(qp.dims());
    NewtonStep a(qp.dims()), b(qp.dims()), c(qp.dims());
    ASSERT_TRUE(sparse.factor(qp, sys) && sparse.solve(qp, sys, a)) << "ne " << ne;
    ASSERT_TRUE(sparse.factor(qp, folded) && sparse.solve(qp, folded, b)) << "ne " << ne;
    ASSERT_TRUE(riccati.factorAndSolve(qp, sys, c)) << "ne " << ne;
    EXPECT_EQ(a.dx, b.dx) << "ne " << ne;
    EXPECT_EQ(a.du, b.du) << "ne " << ne;
    EXPECT_EQ(a.dpi, b.dpi) << "ne " << ne;
    const double scale = 1.0 + c.du.cwiseAbs().maxCoeff() + c.dx.cwiseAbs().maxCoeff();
    EXPECT_LE((a.du - c.du).cwiseAbs().maxCoeff(), 1e-9 * scale) << "ne " << ne;
    EXPECT_LE((a.dx - c.dx).cwiseAbs().maxCoeff(), 1e-9 * scale) << "ne " << ne;
    EXPECT_LE((a.dpi - c.dpi).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + c.dpi.cwiseAbs().maxCoeff()))
        << "ne " << ne;
    if (ne > 0) {
      EXPECT_LE((a.dnu - c.dnu).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + c.dnu.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(SparseKktIpm, AgreesWithRiccatiIpmOnRandomConstrainedQps) {
  for (int ne : {0, 1}) {
    for (unsigned seed = 1; seed <= 8; ++seed) {
      RandomQpOptions o;
      o.seed = seed;
      o.nu = 3;
      o.ne = ne;
      o.u_bound = 0.5;
      const LtvQp qp = randomQp(o);
      RiccatiIpmSolver riccati(qp.dims());
      SparseKktIpmSolver sparse(qp.dims());
      QpResult a, b;
      riccati.solve(qp, a);
      sparse.solve(qp, b);
      ASSERT_EQ(a.status, SolveStatus::Success) << "seed " << seed << " ne " << ne;
      ASSERT_EQ(b.status, SolveStatus::Success) << "seed " << seed << " ne " << ne;
      const auto e = kktError(qp, b);
      EXPECT_LE(std::max({e.stationarity, e.primal, e.complementarity}), 1e-8) << "seed " << seed;
      EXPECT_LE(maxDiff(a.x, b.x), 1e-6) << "seed " << seed << " ne " << ne;
      EXPECT_LE(maxDiff(a.u, b.u), 1e-6) << "seed " << seed << " ne " << ne;
      EXPECT_LE(maxDiff(a.costate, b.costate), 1e-6) << "seed " << seed << " ne " << ne;
      EXPECT_LE(maxDiff(a.input_multiplier, b.input_multiplier), 1e-6) << "seed " << seed;
      EXPECT_LE(maxDiff(a.eq_multiplier, b.eq_multiplier), 1e-6) << "seed " << seed;
      EXPECT_NEAR(a.objective, b.objective, 1e-6 * (1 + std::abs(a.objective)));
      // Same algorithm, same iterates up to rounding: the iteration counts match.
      EXPECT_NEAR(a.iterations, b.iterations, 1) << "seed " << seed;
    }
  }
}

// QpSettings::try_unconstrained on both backends: with loose bounds both return the
// unconstrained minimiser after one factorisation, and the two agree.
TEST(SparseKktIpm, UnconstrainedCheckAgreesWithRiccatiIpm) {
  RandomQpOptions o;
  o.seed = 6;
  o.nu = 3;
  o.ne = 1;
  LtvQp qp = randomQp(o);
  octane::testing::scaleBounds(qp, 1e3);
  QpSettings settings;
  settings.try_unconstrained = true;
  RiccatiIpmSolver riccati(qp.dims(), settings);
  SparseKktIpmSolver sparse(qp.dims(), settings);
  QpResult a, b;
  riccati.solve(qp, a);
  sparse.solve(qp, b);
  ASSERT_EQ(a.status, SolveStatus::Success);
  ASSERT_EQ(b.status, SolveStatus::Success);
  EXPECT_TRUE(a.unconstrained);
  EXPECT_TRUE(b.unconstrained);
  EXPECT_LE(maxDiff(a.x, b.x), 1e-8);
  EXPECT_LE(maxDiff(a.u, b.u), 1e-8);
  EXPECT_LE(maxDiff(a.costate, b.costate), 1e-8);
  EXPECT_LE(maxDiff(a.eq_multiplier, b.eq_multiplier), 1e-8);
}

// Pure state equalities (F = 0) on stages k >= 1: the sparse KKT handles them; the Riccati
// backend's stage KKT is singular and it says so with NumericalError.
TEST(SparseKktIpm, SolvesPureStateEqualitiesTheRiccatiBackendCannot) {
  RandomQpOptions o;
  o.ne = 1;
  o.state_bounds = false;
  o.ng = 0;
  o.ng_terminal = 0;
  o.u_bound = 50.0;  // loose enough that the equalities can be met from x0
  LtvQp qp = randomQp(o);
  for (int k = 0; k < o.N; ++k) {
    LtvQpStage& s = qp.stage(k);
    s.F.setZero();
    if (k == 0) {
      s.E.setZero();
      s.f.setZero();
    } else {
      s.E.setZero();
      s.E(0, 0) = 1.0;
      s.E(0, 1) = -0.5;
      s.f[0] = 0.05;
    }
  }
  SparseKktIpmSolver sparse(qp.dims());
  QpResult r;
  sparse.solve(qp, r);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.iterations << " " << r.stationarity_residual << " "
                                            << r.primal_residual << " " << r.duality_gap;
  const auto e = kktError(qp, r);
  EXPECT_LE(std::max({e.stationarity, e.primal, e.complementarity}), 1e-7);
  RiccatiIpmSolver riccati(qp.dims());
  QpResult rr;
  riccati.solve(qp, rr);
  EXPECT_EQ(rr.status, SolveStatus::NumericalError);
}

TEST(SparseKktIpm, ReportsInfeasibility) {
  RandomQpOptions o;
  LtvQp qp = randomQp(o);
  // x_N must leave the box [-1, 1] that bounds it: contradictory through the terminal rows.
  qp.terminal().G.setZero();
  qp.terminal().G(0, 0) = 1.0;
  qp.terminal().d_lo[0] = 5.0;
  qp.terminal().d_hi[0] = 6.0;
  SparseKktIpmSolver solver(qp.dims());
  QpResult r;
  solver.solve(qp, r);
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
  RiccatiIpmSolver riccati(qp.dims());
  riccati.solve(qp, r);
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
}

TEST(SparseKktIpm, PatternIsBuiltOnce) {
  RandomQpOptions o;
  LtvQp qp = randomQp(o);
  SparseKktIpmSolver solver(qp.dims());
  const long n = solver.kkt().dimension();
  EXPECT_EQ(n, o.N * (o.nu + o.ne + 2 * o.nx));
  QpResult r;
  solver.solve(qp, r);
  const long fill = solver.kkt().factorNonzeros();
  qp.x0() *= 0.5;
  solver.solve(qp, r);
  EXPECT_EQ(solver.kkt().factorNonzeros(), fill);
  // Banded structure: the factor grows linearly in N, far below a dense factor.
  EXPECT_LT(fill, n * n / 4);
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  octane::testing::AllocationCounter count;
  solver.solve(qp, r);
  std::cout << "[ measured ] allocations in a sparse-KKT solve after the first: "
            << count.allocations() << "\n";
  EXPECT_EQ(r.status, SolveStatus::Success);
}

TEST(SparseKktIpm, RejectsNonPositiveRegularization) {
  RandomQpOptions o;
  QpSettings s;
  s.kkt_regularization = 0.0;
  EXPECT_THROW(SparseKktIpmSolver(randomDims(o), s), Error);
}

}  // namespace
}  // namespace octane::solvers

namespace octane::solvers {
namespace {

// 300 random QPs of varied sizes: the Riccati IPM ends every one with a definite verdict
// (solved, or proven infeasible), and where both backends solve they agree.
TEST(SparseKktIpm, RandomSweepGivesDefiniteVerdictsAndAgreement) {
  int solved = 0, infeasible = 0;
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 300; ++seed) {
    RandomQpOptions o;
    o.seed = seed;
    o.N = 5 + static_cast<int>(seed % 20);
    o.nx = 2 + static_cast<int>(seed % 6);
    o.nu = 1 + static_cast<int>(seed % 4);
    o.ne = seed % 3 == 0 ? 1 : 0;
    o.u_bound = 0.2 + 0.1 * (seed % 5);
    const LtvQp qp = randomQp(o);
    RiccatiIpmSolver riccati(qp.dims());
    SparseKktIpmSolver sparse(qp.dims());
    QpResult a, b;
    riccati.solve(qp, a);
    sparse.solve(qp, b);
    ASSERT_TRUE(a.status == SolveStatus::Success || a.status == SolveStatus::Infeasible)
        << "seed " << seed << ": " << toString(a.status);
    if (a.status == SolveStatus::Success) {
      ++solved;
      EXPECT_EQ(b.status, SolveStatus::Success) << "seed " << seed;
      if (b.status == SolveStatus::Success) worst = std::max(worst, maxDiff(a.u, b.u));
    } else {
      ++infeasible;
      // The sparse backend never claims a solution of a problem proven infeasible.
      EXPECT_NE(b.status, SolveStatus::Success) << "seed " << seed;
    }
  }
  std::cout << "[ measured ] solved " << solved << ", proven infeasible " << infeasible
            << ", worst input difference " << worst << "\n";
  EXPECT_GT(solved, 200);
  EXPECT_LE(worst, 1e-6);
}

}  // namespace
}  // namespace octane::solvers

namespace octane::solvers {
namespace {

// The paper's size with bounds on the 12 outputs (contact wrenches) as general rows: the barrier
// terms of many active rows make the stage matrices badly scaled near the solution; both
// backends still converge (relative stationarity test, regularised refactorisation) and agree.
TEST(SparseKktIpm, PaperSizedQpWithOutputBoundsConverges) {
  LtvQpDimensions d;
  d.N = 20;
  d.nx = 40;
  d.nu = 20;
  d.nz = 12;
  d.ng = 12;
  d.state_bounds = true;
  LtvQp qp(d);
  std::mt19937 gen(42);
  std::uniform_real_distribution<double> U(-1, 1);
  auto rnd = [&](int r, int c) {
    return Matrix(Matrix::NullaryExpr(r, c, [&] { return U(gen); }));
  };
  const Matrix M = rnd(40, 40);
  const Matrix A0 = 0.99 * Matrix::Identity(40, 40) + 0.01 * (M - M.transpose());
  const Matrix B0 = 0.1 * rnd(40, 20);
  for (int k = 0; k < d.N; ++k) {
    LtvQpStage& s = qp.stage(k);
    s.A = A0 + 0.005 * rnd(40, 40);
    s.B = B0 + 0.01 * rnd(40, 20);
    s.c = 0.01 * rnd(40, 1);
    s.Q = Matrix::Identity(40, 40);
    s.R = 0.1 * Matrix::Identity(20, 20);
    s.Cz = 0.2 * rnd(12, 40);
    s.Dz = rnd(12, 20);
    s.W = 0.1 * Matrix::Identity(12, 12);
    s.z_ref = 0.5 * rnd(12, 1);
    s.u_lb.setConstant(-0.5);
    s.u_ub.setConstant(0.5);
    s.x_lb.setConstant(-2.2);
    s.x_ub.setConstant(2.2);
    s.G = s.Cz;  // bounds on z = Cz x + Dz u (ez = 0)
    s.H = s.Dz;
    s.d_lo.setConstant(-0.8);
    s.d_hi.setConstant(0.8);
  }
  qp.terminal().Q = 10.0 * Matrix::Identity(40, 40);
  qp.x0() = 2.0 * rnd(40, 1);
  RiccatiIpmSolver riccati(d);
  SparseKktIpmSolver sparse(d);
  QpResult a, b;
  riccati.solve(qp, a);
  sparse.solve(qp, b);
  ASSERT_EQ(a.status, SolveStatus::Success) << a.iterations << " " << a.stationarity_residual;
  ASSERT_EQ(b.status, SolveStatus::Success) << b.iterations << " " << b.stationarity_residual;
  EXPECT_GT((a.row_multiplier.array().abs() > 1e-6).count(), 50);
  EXPECT_LE(maxDiff(a.u, b.u), 1e-6);
  const auto e = kktError(qp, a);
  EXPECT_LE(std::max({e.stationarity, e.primal, e.complementarity}), 1e-7);
}

}  // namespace
}  // namespace octane::solvers
