#include "octane/solvers/dense_qp/dense_qp_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/LU>
#include <Eigen/QR>

#include "octane/core/error.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/dense_qp_nlp.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
using octane::solvers::BoundSide;
using octane::solvers::DenseQpInfeasibility;
using octane::solvers::DenseQpSettings;
using octane::solvers::DenseQpSolver;
using octane::solvers::DenseQpStatus;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Qp {
  Matrix H;
  Vector g;
  Matrix A;
  Vector b;
  Vector lb;
  Vector ub;
};

Matrix randomSpd(int n, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Matrix M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = N(rng);
  return M * M.transpose() + 0.5 * Matrix::Identity(n, n);
}

Qp randomQp(int n, int m, double bound, double g_scale, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Qp qp;
  qp.H = randomSpd(n, rng);
  qp.g = Vector::NullaryExpr(n, [&] { return g_scale * N(rng); });
  qp.A = Matrix::NullaryExpr(m, n, [&] { return N(rng); });
  qp.b = Vector::NullaryExpr(m, [&] { return 0.3 * N(rng); });
  qp.lb = Vector::Constant(n, -bound);
  qp.ub = Vector::Constant(n, bound);
  return qp;
}

// Equality-constrained QP with the entries in `fixed` held at `values`, solved by a full-pivoting
// LU of the KKT matrix. Returns false when that KKT matrix is singular.
bool solveWithFixed(const Qp& qp, const std::vector<int>& state, Vector& x) {
  const int n = static_cast<int>(qp.H.rows());
  const int m = static_cast<int>(qp.A.rows());
  int nf = 0;
  for (int s : state) nf += s != 0;
  const int K = n + m + nf;
  Matrix kkt = Matrix::Zero(K, K);
  Vector rhs = Vector::Zero(K);
  kkt.topLeftCorner(n, n) = qp.H;
  kkt.block(0, n, n, m) = qp.A.transpose();
  kkt.block(n, 0, m, n) = qp.A;
  rhs.head(n) = -qp.g;
  rhs.segment(n, m) = qp.b;
  int row = n + m;
  for (int i = 0; i < n; ++i) {
    if (state[i] == 0) continue;
    kkt(row, i) = 1.0;
    kkt(i, row) = 1.0;
    rhs(row) = state[i] == 1 ? qp.lb(i) : qp.ub(i);
    ++row;
  }
  Eigen::FullPivLU<Matrix> lu(kkt);
  if (lu.rank() < K) return false;
  x = lu.solve(rhs).head(n);
  return true;
}

double objective(const Qp& qp, const Vector& x) { return 0.5 * x.dot(qp.H * x) + qp.g.dot(x); }

// Enumerates all 3^n assignments {free, lower, upper}; the best feasible candidate is the
// optimum of the convex QP. Returns false when no candidate is feasible (the QP is infeasible).
bool bruteForce(const Qp& qp, Vector& best) {
  const int n = static_cast<int>(qp.H.rows());
  std::vector<int> state(n, 0);
  double best_f = kInf;
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  for (int code = 0; code < total; ++code) {
    int c = code;
    for (int i = 0; i < n; ++i) {
      state[i] = c % 3;
      c /= 3;
    }
    Vector x;
    if (!solveWithFixed(qp, state, x)) continue;
    const double viol = std::max((qp.lb - x).maxCoeff(), (x - qp.ub).maxCoeff());
    if (viol > 1e-9) continue;
    if (qp.A.rows() > 0 && (qp.A * x - qp.b).cwiseAbs().maxCoeff() > 1e-9) continue;
    const double f = objective(qp, x);
    if (f < best_f) {
      best_f = f;
      best = x;
    }
  }
  return best_f < kInf;
}

DenseQpStatus solve(DenseQpSolver& solver, const Qp& qp) {
  return solver.solve(qp.H, qp.g, qp.A, qp.b, qp.lb, qp.ub);
}

void expectKkt(const DenseQpSolver& solver, const Qp& qp, double tol) {
  const Vector& x = solver.solution();
  const Vector stat =
      qp.H * x + qp.g - qp.A.transpose() * solver.equalityMultipliers() - solver.boundMultipliers();
  EXPECT_LT(stat.cwiseAbs().maxCoeff(), tol);
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double z = solver.boundMultipliers()(i);
    EXPECT_GE(x(i), qp.lb(i) - 1e-10);
    EXPECT_LE(x(i), qp.ub(i) + 1e-10);
    if (z > 0) {
      EXPECT_NEAR(x(i), qp.lb(i), 1e-9);
    }
    if (z < 0) {
      EXPECT_NEAR(x(i), qp.ub(i), 1e-9);
    }
  }
  EXPECT_LT(solver.equalityResidual(), 1e-9);
}

TEST(DenseQpSolver, MatchesUnboundedKktSolutionWhenNoBoundIsActive) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    Qp qp = randomQp(32, 26, 1e6, 1.0, rng);
    if (trial % 2 == 0) {
      qp.lb.setConstant(-kInf);
      qp.ub.setConstant(kInf);
    }
    Vector x_ref;
    ASSERT_TRUE(solveWithFixed(qp, std::vector<int>(32, 0), x_ref));
    DenseQpSolver solver(32, 26);
    ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);
    EXPECT_LT((solver.solution() - x_ref).cwiseAbs().maxCoeff(), 1e-9 * (1 + x_ref.norm()));
    EXPECT_TRUE(solver.activeBounds().empty());
    EXPECT_EQ(solver.iterations(), 0);
    expectKkt(solver, qp, 1e-8);
  }
}

TEST(DenseQpSolver, MatchesBruteForceEnumerationOfActiveSets) {
  std::mt19937 rng(2);
  int feasible = 0;
  int infeasible = 0;
  int with_active = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 3 + trial % 4;  // 3..6
    const int m = trial % 3 == 0 ? 0 : 1 + trial % 2;
    Qp qp = randomQp(n, m, 0.4, 3.0, rng);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    for (int i = 0; i < n; ++i) {  // asymmetric, sometimes one-sided or infinite bounds
      qp.lb(i) += U(rng);
      qp.ub(i) = qp.lb(i) + 0.2 + std::abs(U(rng));
      if (trial % 5 == 1 && i == 0) qp.lb(i) = -kInf;
      if (trial % 7 == 2 && i == 1) qp.ub(i) = kInf;
    }
    Vector x_ref;
    const bool ref_feasible = bruteForce(qp, x_ref);
    DenseQpSolver solver(n, m);
    const DenseQpStatus status = solve(solver, qp);
    if (ref_feasible) {
      ++feasible;
      ASSERT_EQ(status, DenseQpStatus::Success) << "trial " << trial;
      EXPECT_LT((solver.solution() - x_ref).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
      EXPECT_NEAR(solver.objective(), objective(qp, x_ref),
                  1e-8 * (1 + std::abs(solver.objective())));
      expectKkt(solver, qp, 1e-8);
      with_active += !solver.activeBounds().empty();
    } else {
      ++infeasible;
      ASSERT_EQ(status, DenseQpStatus::Infeasible) << "trial " << trial;
      EXPECT_EQ(solver.infeasibleReason(), DenseQpInfeasibility::BoundsAndEqualities);
    }
  }
  // The test would be vacuous without both outcomes and active bounds.
  EXPECT_GT(feasible, 100);
  EXPECT_GT(infeasible, 10);
  EXPECT_GT(with_active, 80);
}

TEST(DenseQpSolver, WarmStartGivesTheSameSolutionInFewerIterations) {
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  Qp qp = randomQp(32, 26, 0.5, 10.0, rng);
  qp.H = Matrix::Identity(32, 32) + 0.01 * qp.H;
  qp.lb.setConstant(-0.8);
  qp.ub.setConstant(0.8);
  DenseQpSolver warm(32, 26);
  DenseQpSettings cold_settings;
  cold_settings.warm_start = false;
  DenseQpSolver cold(32, 26, cold_settings);
  int warm_total = 0;
  int cold_total = 0;
  for (int step = 0; step < 30; ++step) {
    for (Eigen::Index i = 0; i < qp.g.size(); ++i) qp.g(i) += 0.05 * N(rng);
    ASSERT_EQ(solve(warm, qp), DenseQpStatus::Success);
    ASSERT_EQ(solve(cold, qp), DenseQpStatus::Success);
    EXPECT_LT((warm.solution() - cold.solution()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_FALSE(warm.activeBounds().empty());
    if (step > 0) {
      warm_total += warm.iterations();
      cold_total += cold.iterations();
    }
  }
  EXPECT_GT(cold_total, 0);
  EXPECT_LT(warm_total, cold_total);
  std::printf("iterations over 29 re-solves: warm %d, cold %d (%zu bounds active at the end)\n",
              warm_total, cold_total, warm.activeBounds().size());
}

TEST(DenseQpSolver, HessianPositiveDefiniteOnlyOnTheNullSpace) {
  std::mt19937 rng(4);
  const int n = 8;
  const int m = 3;
  Qp qp = randomQp(n, m, 1e3, 1.0, rng);
  // H = Z Z^T is singular but positive definite on null(A).
  Eigen::FullPivLU<Matrix> lu(qp.A);
  const Matrix Z = lu.kernel();
  ASSERT_EQ(Z.cols(), n - m);
  qp.H = Z * Z.transpose();
  Vector x_ref;
  ASSERT_TRUE(solveWithFixed(qp, std::vector<int>(n, 0), x_ref));
  DenseQpSolver solver(n, m);
  ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);
  EXPECT_LT((solver.solution() - x_ref).cwiseAbs().maxCoeff(), 1e-8);
  // With active bounds too: brute force on a small box.
  qp.lb.setConstant(-0.3);
  qp.ub.setConstant(0.3);
  qp.g *= 5.0;
  Vector x_bf;
  ASSERT_TRUE(bruteForce(qp, x_bf));
  ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);
  EXPECT_LT((solver.solution() - x_bf).cwiseAbs().maxCoeff(), 1e-7);
  // Indefinite on the null space: an error naming H.
  qp.H = -Matrix::Identity(n, n);
  EXPECT_THROW(solve(solver, qp), octane::Error);
}

TEST(DenseQpSolver, DegenerateCases) {
  const int n = 4;
  Qp qp;
  qp.H = Matrix::Identity(n, n);
  qp.g = Vector::Zero(n);
  qp.A = Matrix::Ones(2, n);
  qp.A.row(1) = qp.A.row(0);  // a repeated, consistent equality row
  qp.b = Vector::Constant(2, 2.0);
  qp.lb = Vector::Constant(n, 0.5);  // the unconstrained optimum (0.5 each) sits on every bound
  qp.ub = Vector::Constant(n, 2.0);
  DenseQpSolver solver(n, 2);
  ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);
  EXPECT_LT((solver.solution() - Vector::Constant(n, 0.5)).norm(), 1e-12);
  // Fixed entries (lb == ub) and a weakly active bound.
  qp.lb << 1.0, 0.0, 0.0, -1.0;
  qp.ub << 1.0, 2.0, 2.0, 0.0;
  qp.g << 0.0, 0.0, 0.0, 0.0;
  ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);
  // s0 = 1, remaining sum 1 spread over s1, s2, s3 with s3 <= 0: the minimum-norm split is
  // (0.5, 0.5, 0) with s3 exactly at its (weakly active) upper bound.
  Vector expected(n);
  expected << 1.0, 0.5, 0.5, 0.0;
  EXPECT_LT((solver.solution() - expected).norm(), 1e-12);
  EXPECT_LT(solver.equalityResidual(), 1e-12);
  // The same with warm start (re-solve) must agree.
  ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);
  EXPECT_LT((solver.solution() - expected).norm(), 1e-12);
}

TEST(DenseQpSolver, ReportsInconsistentEqualities) {
  const int n = 4;
  DenseQpSolver solver(n, 2);
  Matrix A = Matrix::Ones(2, n);
  Vector b(2);
  b << 1.0, 2.0;  // the same row asks for two sums
  const Vector inf = Vector::Constant(n, kInf);
  EXPECT_EQ(solver.solve(Matrix::Identity(n, n), Vector::Zero(n), A, b, -inf, inf),
            DenseQpStatus::Infeasible);
  EXPECT_EQ(solver.infeasibleReason(), DenseQpInfeasibility::InconsistentEqualities);
  EXPECT_EQ(solver.infeasibleIndex(), 1);
}

TEST(DenseQpSolver, ReportsBoundsThatNoAllocationMeets) {
  const int n = 5;
  DenseQpSolver solver(n, 1);
  const Matrix A = Matrix::Ones(1, n);
  const Vector b = Vector::Constant(1, 10.0);  // five entries in [0, 1] cannot sum to 10
  EXPECT_EQ(
      solver.solve(Matrix::Identity(n, n), Vector::Zero(n), A, b, Vector::Zero(n), Vector::Ones(n)),
      DenseQpStatus::Infeasible);
  EXPECT_EQ(solver.infeasibleReason(), DenseQpInfeasibility::BoundsAndEqualities);
  EXPECT_EQ(solver.infeasibleSide(), BoundSide::Upper);
  EXPECT_GE(solver.infeasibleIndex(), 0);
  // Loosened to exactly feasible: success at the vertex.
  EXPECT_EQ(solver.solve(Matrix::Identity(n, n), Vector::Zero(n), A, b, Vector::Zero(n),
                         Vector::Constant(n, 2.0)),
            DenseQpStatus::Success);
  EXPECT_LT((solver.solution() - Vector::Constant(n, 2.0)).norm(), 1e-12);
}

TEST(DenseQpSolver, StopsAtTheIterationCap) {
  std::mt19937 rng(5);
  Qp qp = randomQp(10, 3, 0.05, 10.0, rng);
  DenseQpSettings s;
  s.max_iterations = 1;
  DenseQpSolver solver(10, 3, s);
  EXPECT_EQ(solve(solver, qp), DenseQpStatus::MaxIterations);
}

TEST(DenseQpSolver, RejectsBadInput) {
  DenseQpSolver solver(3, 1);
  const Matrix H = Matrix::Identity(3, 3);
  const Vector g = Vector::Zero(3);
  const Matrix A = Matrix::Ones(1, 3);
  const Vector b = Vector::Ones(1);
  Vector lb = Vector::Zero(3);
  Vector ub = Vector::Ones(3);
  EXPECT_THROW(solver.solve(Matrix::Identity(2, 2), g, A, b, lb, ub), octane::Error);
  EXPECT_THROW(solver.solve(H, Vector::Zero(2), A, b, lb, ub), octane::Error);
  lb(1) = 2.0;
  EXPECT_THROW(solver.solve(H, g, A, b, lb, ub), octane::Error);
  lb(1) = std::nan("");
  EXPECT_THROW(solver.solve(H, g, A, b, lb, ub), octane::Error);
  lb(1) = 0.0;
  Matrix Hn = H;
  Hn(0, 0) = std::nan("");
  EXPECT_THROW(solver.solve(Hn, g, A, b, lb, ub), octane::Error);
  DenseQpSettings bad;
  bad.bound_tolerance = -1.0;
  EXPECT_THROW(DenseQpSolver(3, 1, bad), octane::Error);
  EXPECT_THROW(DenseQpSolver(3, 4), octane::Error);
  try {
    lb(2) = 5.0;
    solver.solve(H, g, A, b, lb, ub);
    FAIL();
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("entry 2"), std::string::npos) << e.what();
  }
}

TEST(DenseQpSolver, SolveDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  std::mt19937 rng(6);
  Qp qp = randomQp(32, 26, 0.5, 10.0, rng);
  qp.H = Matrix::Identity(32, 32) + 0.01 * qp.H;
  DenseQpSolver solver(32, 26);
  ASSERT_EQ(solve(solver, qp), DenseQpStatus::Success);  // warm-up, then warm-started solves
  ASSERT_FALSE(solver.activeBounds().empty());
  {
    octane::testing::AllocationCounter count;
    EXPECT_EQ(solve(solver, qp), DenseQpStatus::Success);
    qp.g(0) += 1.0;
    EXPECT_EQ(solve(solver, qp), DenseQpStatus::Success);
    solver.resetWarmStart();
    EXPECT_EQ(solve(solver, qp), DenseQpStatus::Success);
    EXPECT_EQ(count.allocations(), 0);
  }
  // Infeasible and singular-H paths do not allocate either.
  Qp bad = qp;
  bad.lb.setConstant(0.0);
  bad.ub.setConstant(1e-3);
  {
    octane::testing::AllocationCounter count;
    EXPECT_EQ(solve(solver, bad), DenseQpStatus::Infeasible);
    EXPECT_EQ(count.allocations(), 0);
  }
}

// General rows c_lo <= C s <= c_hi: a QP with 12 unknowns, 6 equalities and 22 two-sided rows
// (the size of the reduced OCA-box), feasible by construction around s_feasible.
struct RowQp {
  Qp qp;
  Matrix C;
  Vector c_lo, c_hi;
};

RowQp randomRowQp(std::mt19937& rng, double width) {
  std::normal_distribution<double> N(0.0, 1.0);
  RowQp r;
  const int n = 12, m = 6, mi = 22;
  r.qp.H = randomSpd(n, rng);
  r.qp.g = Vector::NullaryExpr(n, [&] { return 10.0 * N(rng); });
  r.qp.A = Matrix::NullaryExpr(m, n, [&] { return N(rng); });
  const Vector s0 = Vector::NullaryExpr(n, [&] { return 0.3 * N(rng); });
  r.qp.b = r.qp.A * s0;
  r.qp.lb = Vector::Constant(n, -kInf);
  r.qp.ub = Vector::Constant(n, kInf);
  r.C = Matrix::NullaryExpr(mi, n, [&] { return N(rng); });
  const Vector c0 = r.C * s0;
  r.c_lo = c0.array() - width;
  r.c_hi = c0.array() + width;
  r.c_lo(3) = -kInf;  // one-sided rows too
  r.c_hi(7) = kInf;
  return r;
}

TEST(DenseQpSolver, GeneralRowsMatchTheSlackFormulationAndIpopt) {
  std::mt19937 rng(21);
  int with_active_rows = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const RowQp r = randomRowQp(rng, 1.0);
    const int n = 12, m = 6, mi = 22;
    DenseQpSolver rows(n, m, mi, DenseQpSettings{});
    ASSERT_EQ(rows.solve(r.qp.H, r.qp.g, r.qp.A, r.qp.b, r.qp.lb, r.qp.ub, r.C, r.c_lo, r.c_hi),
              DenseQpStatus::Success);
    with_active_rows += rows.activeRowCount() > 0 ? 1 : 0;
    // Slack form: variables (s, t), t = C s, bounds on t; H is PD only on the null space.
    Matrix H2 = Matrix::Zero(n + mi, n + mi);
    H2.topLeftCorner(n, n) = r.qp.H;
    Vector g2 = Vector::Zero(n + mi);
    g2.head(n) = r.qp.g;
    Matrix A2 = Matrix::Zero(m + mi, n + mi);
    A2.topLeftCorner(m, n) = r.qp.A;
    A2.bottomLeftCorner(mi, n) = r.C;
    A2.bottomRightCorner(mi, mi) = -Matrix::Identity(mi, mi);
    Vector b2 = Vector::Zero(m + mi);
    b2.head(m) = r.qp.b;
    Vector lb2(n + mi), ub2(n + mi);
    lb2 << r.qp.lb, r.c_lo;
    ub2 << r.qp.ub, r.c_hi;
    DenseQpSolver slack(n + mi, m + mi);
    ASSERT_EQ(slack.solve(H2, g2, A2, b2, lb2, ub2), DenseQpStatus::Success);
    const Vector& x = rows.solution();
    EXPECT_LT((x - slack.solution().head(n)).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + x.norm()));
    EXPECT_LT(rows.boundViolation(), 1e-9);
    // Stationarity: H s + g = A^T y + C^T w.
    const Vector stat = r.qp.H * x + r.qp.g - r.qp.A.transpose() * rows.equalityMultipliers() -
                        r.C.transpose() * rows.rowMultipliers();
    EXPECT_LT(stat.cwiseAbs().maxCoeff(), 1e-8 * (1.0 + r.qp.g.norm()));
    if (trial < 5) {
      Matrix A3(m + mi, n);
      A3 << r.qp.A, r.C;
      Vector lo(m + mi), hi(m + mi);
      lo << r.qp.b, r.c_lo;
      hi << r.qp.b, r.c_hi;
      octane::testing::DenseQpNlp nlp(r.qp.H, r.qp.g, A3, lo, hi, r.qp.lb, r.qp.ub);
      octane::solvers::IpoptSettings is;
      is.tolerance = 1e-12;
      is.constraint_tolerance = 1e-12;
      const octane::NlpResult res = octane::solvers::IpoptSolver(is).solve(nlp);
      ASSERT_EQ(res.status, octane::SolveStatus::Success) << res.solver_status;
      EXPECT_LT((res.x - x).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + x.norm()));
    }
  }
  EXPECT_GT(with_active_rows, 30);
}

TEST(DenseQpSolver, ReportsRowsThatCannotHoldAndDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  std::mt19937 rng(22);
  RowQp r = randomRowQp(rng, 0.5);
  DenseQpSolver solver(12, 6, 22, DenseQpSettings{});
  ASSERT_EQ(solver.solve(r.qp.H, r.qp.g, r.qp.A, r.qp.b, r.qp.lb, r.qp.ub, r.C, r.c_lo, r.c_hi),
            DenseQpStatus::Success);
  {
    octane::testing::AllocationCounter count;
    r.qp.g(0) += 0.5;
    EXPECT_EQ(solver.solve(r.qp.H, r.qp.g, r.qp.A, r.qp.b, r.qp.lb, r.qp.ub, r.C, r.c_lo, r.c_hi),
              DenseQpStatus::Success);
    EXPECT_EQ(count.allocations(), 0);
  }
  // Row 5 forced far from where the equalities and the other rows allow.
  r.c_lo(5) = 1e6;
  r.c_hi(5) = 2e6;
  EXPECT_EQ(solver.solve(r.qp.H, r.qp.g, r.qp.A, r.qp.b, r.qp.lb, r.qp.ub, r.C, r.c_lo, r.c_hi),
            DenseQpStatus::Infeasible);
  EXPECT_EQ(solver.infeasibleReason(), DenseQpInfeasibility::BoundsAndEqualities);
  EXPECT_GE(solver.infeasibleRow(), 0);
  EXPECT_EQ(solver.infeasibleIndex(), -1);
  // Bad rows.
  r.c_lo(5) = 3e6;
  EXPECT_THROW(solver.solve(r.qp.H, r.qp.g, r.qp.A, r.qp.b, r.qp.lb, r.qp.ub, r.C, r.c_lo, r.c_hi),
               octane::Error);
  const Matrix wrong = Matrix::Zero(21, 12);
  EXPECT_THROW(
      solver.solve(r.qp.H, r.qp.g, r.qp.A, r.qp.b, r.qp.lb, r.qp.ub, wrong, r.c_lo, r.c_hi),
      octane::Error);
  EXPECT_THROW(DenseQpSolver(12, 6, -1, DenseQpSettings{}), octane::Error);
}

}  // namespace
