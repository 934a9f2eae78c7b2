#include "octane/solvers/qp/riccati_ipm.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include <limits>

#include "octane/core/error.hpp"
#include "octane/solvers/riccati/riccati.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "random_qp.hpp"

namespace octane::solvers {
namespace {

using testing::kktError;
using testing::randomQp;
using testing::RandomQpOptions;

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(RiccatiIpm, UnconstrainedEqualsFiniteHorizonLqr) {
  const int N = 15, nx = 4, nu = 2;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&](int r, int c) {
    return Matrix(Matrix::NullaryExpr(r, c, [&] { return U(gen); }));
  };
  const Matrix A = Matrix::Identity(nx, nx) + 0.2 * rnd(nx, nx);
  const Matrix B = rnd(nx, nu);
  const Matrix L = rnd(nx + nu, nx + nu);
  const Matrix H = L * L.transpose() + 0.5 * Matrix::Identity(nx + nu, nx + nu);
  const Matrix Q = H.topLeftCorner(nx, nx), S = H.bottomLeftCorner(nu, nx),
               R = H.bottomRightCorner(nu, nu);
  const Matrix PN = 2.0 * Matrix::Identity(nx, nx);
  LtvQpDimensions d;
  d.N = N;
  d.nx = nx;
  d.nu = nu;
  LtvQp qp(d);
  qp.setDynamics(A, B, Vector::Zero(nx));
  qp.setStageCost(Q, S, R);
  qp.terminal().Q = PN;
  qp.x0() = rnd(nx, 1);
  RiccatiIpmSolver solver(d);
  QpResult r;
  solver.solve(qp, r);
  ASSERT_EQ(r.status, SolveStatus::Success);
  EXPECT_LE(r.iterations, 2);
  const FiniteHorizonLqr lqr = solveFiniteHorizonLqr(A, B, Q, R, S, PN, N);
  Vector x = qp.x0();
  double cost = 0.0;
  for (int k = 0; k < N; ++k) {
    const Vector u = -lqr.K[static_cast<std::size_t>(k)] * x;
    EXPECT_LE((r.u.col(k) - u).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
    EXPECT_LE((r.x.col(k) - x).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
    cost += 0.5 * x.dot(Q * x) + u.dot(S * x) + 0.5 * u.dot(R * u);
    x = A * x + B * u;
  }
  cost += 0.5 * x.dot(PN * x);
  // The optimal cost is 1/2 x0^T P_0 x0 (the LQR recursion's cost-to-go).
  EXPECT_NEAR(r.objective, 0.5 * qp.x0().dot(lqr.P[0] * qp.x0()), 1e-9 * (1 + std::abs(cost)));
  EXPECT_NEAR(r.objective, cost, 1e-9 * (1 + std::abs(cost)));
  // The costate is the gradient of the cost-to-go: pi_k = P_{k+1} x_{k+1}.
  for (int k = 0; k < N; ++k) {
    const Vector pi = lqr.P[static_cast<std::size_t>(k) + 1] * r.x.col(k + 1);
    EXPECT_LE((r.costate.col(k) - pi).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
  }
}

// Unpenalised states and no terminal weight make P_k singular: the square-root recursion cannot
// factorise it and the classic form takes over, with the same exact answer.
TEST(RiccatiIpm, SingularCostToGoFallsBackToClassicRecursion) {
  const int N = 6, nx = 3, nu = 2;
  Matrix A(nx, nx);
  A << 1, 0.1, 0, 0, 1, 0.1, 0, 0, 1;
  Matrix B(nx, nu);
  B << 0, 0, 0.1, 0, 0, 0.1;
  Matrix Q = Matrix::Zero(nx, nx);
  Q(0, 0) = 1.0;
  const Matrix R = 0.5 * Matrix::Identity(nu, nu), S = Matrix::Zero(nu, nx);
  const Matrix PN = Matrix::Zero(nx, nx);
  LtvQpDimensions d;
  d.N = N;
  d.nx = nx;
  d.nu = nu;
  LtvQp qp(d);
  qp.setDynamics(A, B, Vector::Zero(nx));
  qp.setStageCost(Q, S, R);
  qp.x0() << 1.0, -0.5, 0.25;
  RiccatiNewtonSolver riccati(d);
  NewtonSystem sys(d);
  for (int k = 0; k < N; ++k) {
    sys.Hxx[static_cast<std::size_t>(k)] = Q;
    sys.Huu[static_cast<std::size_t>(k)] = R;
  }
  ASSERT_TRUE(riccati.factor(qp, sys));
  EXPECT_FALSE(riccati.usedSquareRoot());
  RiccatiIpmSolver solver(d);
  QpResult r;
  solver.solve(qp, r);
  ASSERT_EQ(r.status, SolveStatus::Success);
  const FiniteHorizonLqr lqr = solveFiniteHorizonLqr(A, B, Q, R, S, PN, N);
  Vector x = qp.x0();
  for (int k = 0; k < N; ++k) {
    const Vector u = -lqr.K[static_cast<std::size_t>(k)] * x;
    EXPECT_LE((r.u.col(k) - u).cwiseAbs().maxCoeff(), 1e-9) << "stage " << k;
    x = A * x + B * u;
  }
  // With a positive definite terminal weight the square-root form is used.
  sys.Hxx[static_cast<std::size_t>(N)] = Matrix::Identity(nx, nx);
  for (int k = 0; k < N; ++k) sys.Hxx[static_cast<std::size_t>(k)] = Matrix::Identity(nx, nx);
  ASSERT_TRUE(riccati.factor(qp, sys));
  EXPECT_TRUE(riccati.usedSquareRoot());
}

// NewtonSystem's diagonals enter the factorisation as if added to the blocks, and
// factorAndSolve (the backward solve inside the factorisation's loop) gives bit for bit the step
// of factor() then solve(): in the square-root form, in the classic form it falls back to (a
// singular P_N) and in the stage-equality form.
TEST(RiccatiIpm, DiagonalsAndTheFusedSolveMatchTheSeparateCalls) {
  struct Case {
    const char* name;
    int ne;
    bool singular_terminal;
    bool square_root;
  };
  for (const Case& c : {Case{"square root", 0, false, true}, Case{"classic", 0, true, false},
                        Case{"equalities", 1, false, false}}) {
    RandomQpOptions o;
    o.ne = c.ne;
    o.seed = 3;
    const LtvQp qp = randomQp(o);
    const NewtonSystem sys = testing::randomNewtonSystem(qp.dims(), 11, c.singular_terminal);
    const NewtonSystem folded = testing::withDiagonalsFolded(sys);
    RiccatiNewtonSolver riccati(qp.dims());
    NewtonStep reference(qp.dims()), separate(qp.dims()), fused(qp.dims());
    ASSERT_TRUE(riccati.factor(qp, folded)) << c.name;
    ASSERT_TRUE(riccati.solve(qp, folded, reference)) << c.name;
    ASSERT_TRUE(riccati.factor(qp, sys)) << c.name;
    EXPECT_EQ(riccati.usedSquareRoot(), c.square_root) << c.name;
    ASSERT_TRUE(riccati.solve(qp, sys, separate)) << c.name;
    ASSERT_TRUE(riccati.factorAndSolve(qp, sys, fused)) << c.name;
    EXPECT_EQ(riccati.usedSquareRoot(), c.square_root) << c.name;
    for (const NewtonStep* step : {&separate, &fused}) {
      EXPECT_EQ(step->dx, reference.dx) << c.name;
      EXPECT_EQ(step->du, reference.du) << c.name;
      EXPECT_EQ(step->dpi, reference.dpi) << c.name;
      EXPECT_EQ(step->dnu, reference.dnu) << c.name;
    }
    if (c.ne > 0) continue;
    // The step solves the system with the diagonals: stage 1's input condition, by hand
    // (dpi_k is the gradient of the cost-to-go at dx_{k+1}).
    const int k = 1;
    const auto kk = static_cast<std::size_t>(k);
    const Vector gu = sys.Huu[kk] * fused.du.col(k) + sys.duu.col(k).cwiseProduct(fused.du.col(k)) +
                      sys.Hux[kk] * fused.dx.col(k) + sys.gu.col(k) +
                      qp.stage(k).B.transpose() * fused.dpi.col(k);
    EXPECT_LE(gu.cwiseAbs().maxCoeff(), 1e-9) << c.name;
  }
}

TEST(RiccatiIpm, RandomConstrainedQpsSatisfyKkt) {
  int active_rows = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    RandomQpOptions o;
    o.seed = seed;
    const LtvQp qp = randomQp(o);
    RiccatiIpmSolver solver(qp.dims());
    QpResult r;
    solver.solve(qp, r);
    ASSERT_EQ(r.status, SolveStatus::Success) << "seed " << seed;
    const auto e = kktError(qp, r);
    EXPECT_LE(e.stationarity, 1e-8) << "seed " << seed;
    EXPECT_LE(e.primal, 1e-8) << "seed " << seed;
    EXPECT_LE(e.complementarity, 1e-8) << "seed " << seed;
    EXPECT_LE(e.sign, 1e-12) << "seed " << seed;
    EXPECT_LE(r.iterations, 30) << "seed " << seed;
    active_rows += static_cast<int>((r.input_multiplier.array().abs() > 1e-6).count());
  }
  EXPECT_GT(active_rows, 10);  // the bounds do bind: this is not an unconstrained test
}

TEST(RiccatiIpm, StageEqualitiesHold) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    RandomQpOptions o;
    o.seed = seed;
    o.nu = 3;
    o.ne = 1;
    o.u_bound = 0.6;
    const LtvQp qp = randomQp(o);
    RiccatiIpmSolver solver(qp.dims());
    QpResult r;
    solver.solve(qp, r);
    ASSERT_EQ(r.status, SolveStatus::Success) << "seed " << seed;
    const auto e = kktError(qp, r);
    EXPECT_LE(e.stationarity, 1e-8) << "seed " << seed;
    EXPECT_LE(e.primal, 1e-8) << "seed " << seed;
    EXPECT_LE(e.complementarity, 1e-8) << "seed " << seed;
  }
}

// A double integrator with |u| <= 1 cannot reach position 100 in 5 steps.
LtvQp unreachableTarget() {
  LtvQpDimensions d;
  d.N = 5;
  d.nx = 2;
  d.nu = 1;
  d.state_bounds = true;
  LtvQp qp(d);
  Matrix A(2, 2);
  A << 1, 0.1, 0, 1;
  Matrix B(2, 1);
  B << 0.005, 0.1;
  qp.setDynamics(A, B, Vector::Zero(2));
  qp.setStageCost(Matrix::Identity(2, 2), Matrix::Zero(1, 2), Matrix::Identity(1, 1));
  qp.setInputBounds(Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
  qp.terminal().Q = Matrix::Identity(2, 2);
  qp.terminal().x_lb << 100.0, -kInf;
  qp.terminal().x_ub << kInf, kInf;
  return qp;
}

TEST(RiccatiIpm, ContradictoryBoundsThroughDynamicsAreInfeasible) {
  const LtvQp qp = unreachableTarget();
  RiccatiIpmSolver solver(qp.dims());
  QpResult r;
  solver.solve(qp, r);
  EXPECT_EQ(r.status, SolveStatus::Infeasible) << "iterations " << r.iterations;
  EXPECT_LT(r.iterations, 50);
  const std::string row = qp.rowName(r.infeasible_row);
  // The certificate's largest multipliers sit on the terminal target or the input bounds.
  EXPECT_TRUE(row.find("state 0 lower bound") != std::string::npos ||
              row.find("input 0 upper bound") != std::string::npos)
      << row;

  // The same problem with a reachable target is solved.
  LtvQp ok = unreachableTarget();
  ok.terminal().x_lb[0] = 0.01;
  solver.solve(ok, r);
  EXPECT_EQ(r.status, SolveStatus::Success);
}

TEST(RiccatiIpm, CrossedBoundsAreInfeasibleAndNamed) {
  RandomQpOptions o;
  LtvQp qp = randomQp(o);
  qp.input_names = {"left torque", "right torque"};
  qp.stage(3).u_lb[1] = 1.0;
  qp.stage(3).u_ub[1] = 0.5;
  RiccatiIpmSolver solver(qp.dims());
  QpResult r;
  solver.solve(qp, r);
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
  EXPECT_EQ(qp.rowName(r.infeasible_row), "input 'right torque' lower bound, stage 3");
}

TEST(RiccatiIpm, WarmStartCutsIterations) {
  RandomQpOptions o;
  o.N = 20;
  o.seed = 3;
  LtvQp qp = randomQp(o);
  QpSettings settings;
  settings.warm_start = true;
  RiccatiIpmSolver solver(qp.dims(), settings);
  QpResult r;
  solver.solve(qp, r);
  ASSERT_EQ(r.status, SolveStatus::Success);
  int cold = 0, warm = 0;
  std::mt19937 gen(11);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 5; ++trial) {
    // The next control step: a slightly different measured state.
    for (int i = 0; i < o.nx; ++i) qp.x0()[i] += 0.01 * n01(gen);
    solver.solve(qp, r);  // warm (starts from the previous solution)
    ASSERT_EQ(r.status, SolveStatus::Success);
    warm += r.iterations;
    RiccatiIpmSolver fresh(qp.dims());
    QpResult rc;
    fresh.solve(qp, rc);
    ASSERT_EQ(rc.status, SolveStatus::Success);
    cold += rc.iterations;
    EXPECT_LE((rc.u - r.u).cwiseAbs().maxCoeff(), 1e-7);
  }
  std::cout << "[ measured ] iterations over 5 steps: cold " << cold << ", warm " << warm << "\n";
  EXPECT_LT(warm, cold);
}

// Receding horizon: apply u_0, shift the stored solution one stage, solve at the new state.
TEST(RiccatiIpm, ShiftedWarmStartCutsIterationsInClosedLoop) {
  RandomQpOptions o;
  o.N = 15;
  o.seed = 5;
  LtvQp qp = randomQp(o);
  // Time-invariant data so that the shifted problem is the same problem one step later.
  for (int k = 1; k < o.N; ++k) qp.stage(k) = qp.stage(0);
  QpSettings settings;
  settings.warm_start = true;
  RiccatiIpmSolver warm(qp.dims(), settings);
  RiccatiIpmSolver cold(qp.dims());
  QpResult rw, rc;
  warm.solve(qp, rw);
  ASSERT_EQ(rw.status, SolveStatus::Success);
  int warm_iterations = 0, cold_iterations = 0;
  for (int step = 0; step < 6; ++step) {
    const LtvQpStage& s = qp.stage(0);
    qp.x0() = s.A * qp.x0() + s.B * rw.u.col(0) + s.c;
    warm.shiftWarmStart();
    warm.solve(qp, rw);
    cold.solve(qp, rc);
    ASSERT_EQ(rw.status, SolveStatus::Success) << "step " << step;
    ASSERT_EQ(rc.status, SolveStatus::Success) << "step " << step;
    EXPECT_LE((rw.u - rc.u).cwiseAbs().maxCoeff(), 1e-7);
    warm_iterations += rw.iterations;
    cold_iterations += rc.iterations;
  }
  std::cout << "[ measured ] closed loop, 6 steps: cold " << cold_iterations << ", shifted warm "
            << warm_iterations << " iterations\n";
  EXPECT_LT(warm_iterations, cold_iterations);
}

TEST(RiccatiIpm, FailedSolveDoesNotSeedTheWarmStart) {
  QpSettings settings;
  settings.warm_start = true;
  LtvQp bad = unreachableTarget();
  RiccatiIpmSolver solver(bad.dims(), settings);
  QpResult r;
  solver.solve(bad, r);
  ASSERT_EQ(r.status, SolveStatus::Infeasible);
  LtvQp ok = unreachableTarget();
  ok.terminal().x_lb[0] = 0.01;
  solver.solve(ok, r);
  EXPECT_EQ(r.status, SolveStatus::Success);
}

// Loose bounds: the unconstrained minimiser satisfies every row, and the check returns it after
// one factorisation; it is the interior point's solution.
TEST(RiccatiIpm, UnconstrainedCheckReturnsTheSolutionWhenNoRowBinds) {
  for (int ne : {0, 1}) {
    RandomQpOptions o;
    o.ne = ne;
    o.nu = 3;
    o.seed = 3;
    LtvQp qp = randomQp(o);
    octane::testing::scaleBounds(qp, 1e3);
    QpSettings with;
    with.try_unconstrained = true;
    RiccatiIpmSolver checked(qp.dims(), with), plain(qp.dims());
    QpResult rc, rp;
    checked.solve(qp, rc);
    plain.solve(qp, rp);
    ASSERT_EQ(rc.status, SolveStatus::Success) << "ne = " << ne;
    ASSERT_EQ(rp.status, SolveStatus::Success) << "ne = " << ne;
    EXPECT_TRUE(rc.unconstrained);
    EXPECT_FALSE(rp.unconstrained);
    EXPECT_EQ(rc.iterations, 1);
    EXPECT_GT(rp.iterations, 5);
    const auto e = kktError(qp, rc);
    EXPECT_LE(e.stationarity, 1e-10);
    EXPECT_LE(e.primal, 1e-10);
    EXPECT_EQ(rc.input_multiplier.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LE((rc.u - rp.u).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_LE((rc.x - rp.x).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_NEAR(rc.objective, rp.objective, 1e-8 * std::abs(rp.objective));
  }
}

// Binding bounds: the check's candidate violates a row, the interior point runs from its usual
// start and gives the same solution; the next (warm) solve skips the check because the last
// solution had active rows, so it is the plain solver's solve exactly.
TEST(RiccatiIpm, UnconstrainedCheckFallsBackToTheInteriorPointWhenRowsBind) {
  RandomQpOptions o;
  o.seed = 4;
  LtvQp qp = randomQp(o);
  QpSettings with, without;
  with.warm_start = without.warm_start = true;
  with.try_unconstrained = true;
  RiccatiIpmSolver checked(qp.dims(), with), plain(qp.dims(), without);
  QpResult rc, rp;
  checked.solve(qp, rc);
  plain.solve(qp, rp);
  ASSERT_EQ(rc.status, SolveStatus::Success);
  EXPECT_FALSE(rc.unconstrained);
  EXPECT_GT((rc.input_multiplier.array().abs() > 1e-6).count(), 0);  // rows do bind
  EXPECT_EQ(rc.iterations, rp.iterations);
  EXPECT_EQ((rc.u - rp.u).cwiseAbs().maxCoeff(), 0.0);  // the same interior-point run
  qp.x0() *= 0.95;
  checked.solve(qp, rc);
  plain.solve(qp, rp);
  ASSERT_EQ(rc.status, SolveStatus::Success);
  EXPECT_FALSE(rc.unconstrained);
  EXPECT_EQ(rc.iterations, rp.iterations);
  EXPECT_EQ((rc.u - rp.u).cwiseAbs().maxCoeff(), 0.0);
  // After a reset the check is tried again (and misses again).
  checked.resetWarmStart();
  plain.resetWarmStart();
  checked.solve(qp, rc);
  plain.solve(qp, rp);
  EXPECT_FALSE(rc.unconstrained);
  EXPECT_EQ((rc.u - rp.u).cwiseAbs().maxCoeff(), 0.0);
}

TEST(RiccatiIpm, SolveDoesNotAllocate) {
  for (int ne : {0, 1}) {
    RandomQpOptions o;
    o.nu = 3;
    o.ne = ne;
    o.u_bound = 0.6;
    LtvQp qp = randomQp(o);
    for (bool check : {false, true}) {
      QpSettings settings;
      settings.warm_start = true;
      settings.try_unconstrained = check;
      RiccatiIpmSolver solver(qp.dims(), settings);
      QpResult r;
      solver.solve(qp, r);  // sizes the result
      qp.x0() *= 0.9;
      ASSERT_TRUE(octane::testing::allocationCountingWorks());
      octane::testing::AllocationCounter count;
      solver.solve(qp, r);
      solver.shiftWarmStart();
      solver.solve(qp, r);
      solver.resetWarmStart();
      solver.solve(qp, r);  // the unconstrained check runs again (when on)
      EXPECT_EQ(count.allocations(), 0) << "ne = " << ne << ", check " << check;
      EXPECT_EQ(r.status, SolveStatus::Success);
    }
  }
}

TEST(RiccatiIpm, BadInputIsRejectedByName) {
  RandomQpOptions o;
  LtvQp qp = randomQp(o);
  RiccatiIpmSolver solver(qp.dims());
  QpResult r;
  qp.stage(4).A(1, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    solver.solve(qp, r);
    FAIL() << "expected octane::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stage 4 A"), std::string::npos) << e.what();
  }
  qp.stage(4).A(1, 1) = 1.0;
  qp.stage(2).B.resize(1, 1);
  EXPECT_THROW(solver.solve(qp, r), Error);
  RandomQpOptions other = o;
  other.N = 3;
  EXPECT_THROW(solver.solve(randomQp(other), r), Error);
  QpSettings bad;
  bad.step_fraction = 1.5;
  EXPECT_THROW(solver.setSettings(bad), Error);
  QpSettings negative;
  negative.tol_primal = -1e-12;  // named, with the value as given (%g, not 0.000000)
  try {
    negative.validate();
    FAIL() << "expected octane::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tol_primal"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got -1e-12"), std::string::npos) << e.what();
  }
  LtvQpDimensions d;
  d.ne = 2;  // more equalities than inputs
  EXPECT_THROW(LtvQp{d}, Error);
}

TEST(RiccatiIpm, MaxIterationsIsReported) {
  RandomQpOptions o;
  const LtvQp qp = randomQp(o);
  QpSettings settings;
  settings.max_iterations = 2;
  RiccatiIpmSolver solver(qp.dims(), settings);
  QpResult r;
  solver.solve(qp, r);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations);
  EXPECT_EQ(r.iterations, 2);
}

}  // namespace
}  // namespace octane::solvers
