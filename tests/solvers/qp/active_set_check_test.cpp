// QpSettings::try_active_set: the active-set check returns the interior point's solution (to the
// tolerances) when the previous solution's active rows are still the active ones, and leaves the
// interior point's run untouched when they are not. Random LTV QPs (box, one-sided, state and
// general rows, stage equalities), a degenerate QP and a double-integrator MPC loop.

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "random_qp.hpp"

namespace octane::solvers {
namespace {

using testing::kktError;
using testing::randomQp;
using testing::RandomQpOptions;

QpSettings checkedSettings() {
  QpSettings s;
  s.warm_start = true;
  s.try_active_set = true;
  return s;
}

int activeRows(const QpResult& r) {
  return static_cast<int>((r.input_multiplier.array().abs() > 1e-6).count() +
                          (r.state_multiplier.array().abs() > 1e-6).count() +
                          (r.row_multiplier.array().abs() > 1e-6).count() +
                          (r.terminal_row_multiplier.array().abs() > 1e-6).count());
}

void expectSameSolution(const QpResult& a, const QpResult& b, double tol, const char* what) {
  EXPECT_LE((a.u - b.u).cwiseAbs().maxCoeff(), tol) << what;
  EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), tol) << what;
  EXPECT_NEAR(a.objective, b.objective, tol * (1.0 + std::abs(b.objective))) << what;
  const double y = 1.0 + b.input_multiplier.cwiseAbs().maxCoeff();
  EXPECT_LE((a.input_multiplier - b.input_multiplier).cwiseAbs().maxCoeff(), 1e3 * tol * y) << what;
}

// A sequence of nearby QPs (x_0 moved a little each time, as in MPC): after the first solve the
// check answers most of them with one factorisation, and every answer is the plain interior
// point's solution and satisfies the KKT conditions on its own.
TEST(ActiveSetCheck, AgreesWithTheInteriorPointOnNearbyRandomQps) {
  int hits = 0, solves = 0, active = 0;
  for (int ne : {0, 1}) {
    for (unsigned seed = 1; seed <= 8; ++seed) {
      RandomQpOptions o;
      o.seed = seed;
      o.ne = ne;
      o.nu = 3;
      LtvQp qp = randomQp(o);
      RiccatiIpmSolver checked(qp.dims(), checkedSettings()), plain(qp.dims());
      QpResult rc, rp;
      checked.solve(qp, rc);
      ASSERT_EQ(rc.status, SolveStatus::Success) << "seed " << seed;
      EXPECT_FALSE(rc.active_set);  // nothing stored yet
      const Vector x0 = qp.x0();
      for (int step = 1; step <= 4; ++step) {
        qp.x0() = x0 * (1.0 - 2e-3 * step);
        checked.solve(qp, rc);
        plain.solve(qp, rp);
        ASSERT_EQ(rc.status, SolveStatus::Success) << "seed " << seed << " step " << step;
        ASSERT_EQ(rp.status, SolveStatus::Success) << "seed " << seed << " step " << step;
        const auto e = kktError(qp, rc);
        EXPECT_LE(e.stationarity, 1e-8) << "seed " << seed << " step " << step;
        EXPECT_LE(e.primal, 1e-8) << "seed " << seed << " step " << step;
        EXPECT_LE(e.complementarity, 1e-8) << "seed " << seed << " step " << step;
        EXPECT_LE(e.sign, 1e-12) << "seed " << seed << " step " << step;
        // Both meet tolerances of 1e-9; weakly active rows let their solutions differ by more.
        expectSameSolution(rc, rp, 1e-6, "nearby random QP");
        if (rc.active_set) {
          EXPECT_LE(rc.iterations, 3);
          EXPECT_FALSE(rc.unconstrained);
          ++hits;
        }
        active += activeRows(rp) > 0 ? 1 : 0;
        ++solves;
      }
    }
  }
  std::cout << "[ measured ] active-set check: " << hits << " of " << solves << " solves\n";
  EXPECT_EQ(active, solves);        // rows bind in every QP: this is not the unconstrained case
  EXPECT_GE(hits, solves * 3 / 4);  // and the check answers most of them
}

// A jump of x_0 changes the active set: the check's candidate is rejected and the interior point
// runs from the stored iterate exactly as without the check (same iterations, same answer).
TEST(ActiveSetCheck, WrongGuessFallsBackToTheSameInteriorPointRun) {
  RandomQpOptions o;
  o.seed = 4;
  LtvQp qp = randomQp(o);
  QpSettings without;
  without.warm_start = true;
  RiccatiIpmSolver checked(qp.dims(), checkedSettings()), plain(qp.dims(), without);
  QpResult rc, rp;
  checked.solve(qp, rc);
  plain.solve(qp, rp);
  ASSERT_EQ(rc.status, SolveStatus::Success);
  ASSERT_GT(activeRows(rc), 0);
  qp.x0() = -qp.x0();
  checked.solve(qp, rc);
  plain.solve(qp, rp);
  ASSERT_EQ(rc.status, SolveStatus::Success);
  if (!rc.active_set) {  // the passes could not repair the guess: the plain run follows
    EXPECT_GT(rc.discarded_factorisations, 0);
    EXPECT_EQ(rc.iterations, rp.iterations);
    EXPECT_EQ((rc.u - rp.u).cwiseAbs().maxCoeff(), 0.0);
  } else {  // repaired by the passes: still the solution
    EXPECT_LE((rc.u - rp.u).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// Degenerate: the unconstrained minimiser of a double integrator sits exactly on one input bound
// at one stage (active with a zero multiplier), and a second bound is strongly active. Whichever
// side of the degenerate row the stored iterate leans to, the check's answer is the solution.
TEST(ActiveSetCheck, DegenerateBoundGivesTheSolution) {
  LtvQpDimensions d;
  d.N = 12;
  d.nx = 2;
  d.nu = 1;
  LtvQp qp(d);
  Matrix A(2, 2);
  A << 1, 0.1, 0, 1;
  Matrix B(2, 1);
  B << 0.005, 0.1;
  qp.setDynamics(A, B, Vector::Zero(2));
  qp.setStageCost(Matrix::Identity(2, 2), Matrix::Zero(1, 2), 0.1 * Matrix::Identity(1, 1));
  qp.terminal().Q = 10.0 * Matrix::Identity(2, 2);
  qp.x0() << 1.0, 0.0;
  RiccatiIpmSolver free_solver(d);
  QpResult free;
  free_solver.solve(qp, free);
  ASSERT_EQ(free.status, SolveStatus::Success);
  // u_3 bounded exactly at its unconstrained value: degenerate; u_0 bounded well inside: active.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < d.N; ++k) {
    qp.stage(k).u_lb[0] = -kInf;
    qp.stage(k).u_ub[0] = kInf;
  }
  qp.stage(3).u_lb[0] = free.u(0, 3);
  qp.stage(0).u_lb[0] = free.u(0, 0) + 0.5;
  QpSettings tight;
  RiccatiIpmSolver plain(d, tight), checked(d, checkedSettings());
  QpResult rp, rc;
  plain.solve(qp, rp);
  checked.solve(qp, rc);
  ASSERT_EQ(rp.status, SolveStatus::Success);
  // The same QP again: the stored active set is right (with the degenerate row on either side).
  checked.solve(qp, rc);
  ASSERT_EQ(rc.status, SolveStatus::Success);
  EXPECT_TRUE(rc.active_set);
  expectSameSolution(rc, rp, 1e-6, "degenerate, same QP");
  // Moved a little, the degenerate row may switch sides: hit or miss, the answer is the solution.
  for (double scale : {1.0 + 1e-6, 1.0 - 1e-6, 1.0 + 1e-3}) {
    qp.x0() << scale, 0.0;
    plain.solve(qp, rp);
    checked.solve(qp, rc);
    ASSERT_EQ(rc.status, SolveStatus::Success) << scale;
    const auto e = kktError(qp, rc);
    EXPECT_LE(e.stationarity, 1e-8) << scale;
    EXPECT_LE(e.primal, 1e-8) << scale;
    EXPECT_LE(e.complementarity, 1e-8) << scale;
    expectSameSolution(rc, rp, 1e-6, "degenerate");
  }
}

// Receding-horizon MPC of a double integrator (position, velocity) with |u| <= 1 from a distant
// start: the input saturates for many samples, and the end of the saturated stretch moves
// through the horizon. Shifted warm starts plus the check answer most samples; every answer
// equals a cold interior-point solve of the same QP.
TEST(ActiveSetCheck, DoubleIntegratorMpcAtItsInputLimit) {
  LtvQpDimensions d;
  d.N = 20;
  d.nx = 2;
  d.nu = 1;
  LtvQp qp(d);
  Matrix A(2, 2);
  A << 1, 0.1, 0, 1;
  Matrix B(2, 1);
  B << 0.005, 0.1;
  qp.setDynamics(A, B, Vector::Zero(2));
  qp.setStageCost(Matrix::Identity(2, 2), Matrix::Zero(1, 2), 0.01 * Matrix::Identity(1, 1));
  qp.setInputBounds(Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
  qp.terminal().Q = 50.0 * Matrix::Identity(2, 2);
  qp.x0() << -2.0, 0.0;
  QpSettings s = checkedSettings();
  s.try_unconstrained = true;
  RiccatiIpmSolver mpc(d, s), reference(d);
  QpResult r, rr;
  int hits = 0, bound_samples = 0, checked_iterations = 0, cold_iterations = 0;
  for (int sample = 0; sample < 60; ++sample) {
    mpc.solve(qp, r);
    reference.solve(qp, rr);
    ASSERT_EQ(r.status, SolveStatus::Success) << "sample " << sample;
    ASSERT_EQ(rr.status, SolveStatus::Success) << "sample " << sample;
    expectSameSolution(r, rr, 1e-6, "double integrator");
    if (activeRows(rr) > 0) ++bound_samples;
    if (r.active_set) ++hits;
    checked_iterations += r.iterations;
    cold_iterations += rr.iterations;
    qp.x0() = A * qp.x0() + B * r.u.col(0);
    mpc.shiftWarmStart();
  }
  std::cout << "[ measured ] double integrator MPC, 60 samples: " << bound_samples
            << " with active rows, " << hits << " answered by the active-set check; "
            << checked_iterations << " factorisations against " << cold_iterations << " cold\n";
  EXPECT_GE(bound_samples, 10);
  EXPECT_GE(hits, bound_samples / 2);
  EXPECT_LT(checked_iterations, cold_iterations / 3);
}

TEST(ActiveSetCheck, SolveDoesNotAllocate) {
  for (int ne : {0, 1}) {
    RandomQpOptions o;
    o.nu = 3;
    o.ne = ne;
    LtvQp qp = randomQp(o);
    RiccatiIpmSolver solver(qp.dims(), checkedSettings());
    QpResult r;
    solver.solve(qp, r);  // sizes the result
    ASSERT_TRUE(octane::testing::allocationCountingWorks());
    octane::testing::AllocationCounter count;
    qp.x0() *= 0.999;
    solver.solve(qp, r);  // a hit
    const bool hit = r.active_set;
    qp.x0() *= -1.0;
    solver.solve(qp, r);  // a miss, then the interior point
    EXPECT_EQ(count.allocations(), 0) << "ne = " << ne;
    EXPECT_TRUE(hit) << "ne = " << ne;
    EXPECT_EQ(r.status, SolveStatus::Success);
  }
}

}  // namespace
}  // namespace octane::solvers

namespace octane::solvers {
namespace {

// Badly scaled costs, as in MPC with large tracking weights on the states (1e8) and unit input
// weights: the check's answers must still be the solution to the tolerances in the inputs, not
// only in the stationarity residual relative to the large cost (which a point 1e-2 away in u can
// meet). Compared against a cold interior point at tolerances 1e-10.
TEST(ActiveSetCheck, LargeStateWeightsKeepTheInputsExact) {
  int hits = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    RandomQpOptions o;
    o.seed = seed;
    o.nz = 0;
    o.ng = 0;
    o.ng_terminal = 0;
    o.state_bounds = false;
    o.u_bound = 0.2;
    LtvQp qp = randomQp(o);
    for (int k = 0; k < o.N; ++k) {
      qp.stage(k).Q *= 1e8;
      qp.stage(k).S.setZero();
      qp.stage(k).q *= 1e8;
    }
    qp.terminal().Q *= 1e8;
    qp.terminal().q *= 1e8;
    QpSettings s = checkedSettings();
    s.tol_stationarity = s.tol_primal = s.tol_complementarity = 1e-6;
    QpSettings tight;
    tight.tol_stationarity = tight.tol_primal = tight.tol_complementarity = 1e-10;
    RiccatiIpmSolver checked(qp.dims(), s), reference(qp.dims(), tight);
    QpResult rc, rr;
    checked.solve(qp, rc);
    const Vector x0 = qp.x0();
    for (int step = 1; step <= 3; ++step) {
      qp.x0() = x0 * (1.0 - 1e-3 * step);
      checked.solve(qp, rc);
      reference.solve(qp, rr);
      ASSERT_EQ(rc.status, SolveStatus::Success) << seed;
      ASSERT_EQ(rr.status, SolveStatus::Success) << seed;
      ASSERT_GT((rr.input_multiplier.array().abs() > 1e-6).count(), 0) << seed;
      if (rc.active_set) ++hits;
      EXPECT_LE((rc.u - rr.u).cwiseAbs().maxCoeff(), 1e-6) << "seed " << seed << " step " << step;
    }
  }
  EXPECT_GE(hits, 6);
}

}  // namespace
}  // namespace octane::solvers
