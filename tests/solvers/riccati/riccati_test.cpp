#include "octane/solvers/riccati/riccati.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "octane/core/error.hpp"

namespace {

using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;
using octane::solvers::DareSettings;
using octane::solvers::solveDare;
using octane::solvers::solveFiniteHorizonLqr;

Matrix scalar(double v) { return Matrix::Constant(1, 1, v); }

double maxAbs(const Matrix& M) { return M.cwiseAbs().maxCoeff(); }

double spectralRadius(const Matrix& M) {
  return Eigen::EigenSolver<Matrix>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}

// The DARE residual, written out here rather than taken from the solver.
double dareResidual(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
                    const Matrix& S, const Matrix& P) {
  const Matrix N = B.transpose() * P * A + S;
  const Matrix res =
      A.transpose() * P * A - P - N.transpose() * (R + B.transpose() * P * B).inverse() * N + Q;
  return maxAbs(res) / std::max(1.0, maxAbs(P));
}

// The plain Riccati recursion P <- Q + A'PA - (A'PB + S')(R + B'PB)^-1 (B'PA + S) from P = Q,
// iterated until it stops changing: the stabilising solution by value iteration, independent of
// the doubling algorithm under test.
Matrix riccatiFixedPoint(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
                         const Matrix& S) {
  Matrix P = Q;
  for (int it = 0; it < 200000; ++it) {
    const Matrix N = B.transpose() * P * A + S;
    Matrix next =
        Q + A.transpose() * P * A - N.transpose() * (R + B.transpose() * P * B).ldlt().solve(N);
    next = 0.5 * (next + next.transpose());
    const double change = maxAbs(next - P) / std::max(1.0, maxAbs(next));
    P = next;
    if (change < 1e-15) return P;
  }
  ADD_FAILURE() << "the reference recursion did not converge";
  return P;
}

// A 4-state, 2-input system with an unstable and a lightly damped mode.
struct FourState {
  Matrix A{4, 4}, B{4, 2}, Q{4, 4}, R{2, 2}, S{2, 4};
  FourState() {
    A << 1.02, 0.10, 0.00, 0.00, 0.00, 0.98, 0.05, 0.00, 0.01, 0.00, 0.90, 0.20, 0.00, 0.00, -0.20,
        0.95;
    B << 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.05, 0.2;
    Q = Matrix::Identity(4, 4);
    Q(0, 1) = Q(1, 0) = 0.3;
    R << 0.5, 0.1, 0.1, 0.8;
    S << 0.05, 0.0, 0.02, 0.0, 0.0, -0.03, 0.0, 0.04;
  }
};

TEST(SolveDare, ScalarMatchesClosedFormRoot) {
  // x+ = a x + b u, cost q x^2 + r u^2: b^2 p^2 + (r (1 - a^2) - q b^2) p - q r = 0, whose
  // positive root is the stabilising solution, with k = a b p / (r + b^2 p).
  for (const auto& [a, b, q, r] :
       {std::array{2.0, 1.0, 1.0, 1.0}, std::array{0.5, 0.3, 2.0, 0.1},
        std::array{-1.5, 2.0, 0.01, 5.0}, std::array{1.0, 1.0, 1.0, 1.0}}) {
    const double c = r * (1.0 - a * a) - q * b * b;
    const double p = (-c + std::sqrt(c * c + 4.0 * b * b * q * r)) / (2.0 * b * b);
    const double k = a * b * p / (r + b * b * p);
    const auto sol = solveDare(scalar(a), scalar(b), scalar(q), scalar(r));
    ASSERT_EQ(sol.status, SolveStatus::Success) << "a=" << a;
    EXPECT_NEAR(sol.P(0, 0), p, 1e-12 * std::max(1.0, p)) << "a=" << a;
    EXPECT_NEAR(sol.K(0, 0), k, 1e-12 * std::max(1.0, std::abs(k))) << "a=" << a;
    EXPECT_LT(std::abs(a - b * k), 1.0) << "a=" << a;
  }
}

TEST(SolveDare, FourStateMatchesRiccatiRecursionFixedPoint) {
  const FourState s;
  const Matrix S0 = Matrix::Zero(2, 4);
  const auto sol = solveDare(s.A, s.B, s.Q, s.R);
  ASSERT_EQ(sol.status, SolveStatus::Success);
  const Matrix P_ref = riccatiFixedPoint(s.A, s.B, s.Q, s.R, S0);
  EXPECT_LT(maxAbs(sol.P - P_ref) / maxAbs(P_ref), 1e-10);
  const Matrix K_ref =
      (s.R + s.B.transpose() * P_ref * s.B).ldlt().solve(s.B.transpose() * P_ref * s.A);
  EXPECT_LT(maxAbs(sol.K - K_ref), 1e-10);
  EXPECT_LT(dareResidual(s.A, s.B, s.Q, s.R, S0, sol.P), 1e-10);
  EXPECT_LT(sol.residual, 1e-10);
  EXPECT_LT(spectralRadius(s.A - s.B * sol.K), 1.0);
  EXPECT_NEAR(sol.closed_loop_spectral_radius, spectralRadius(s.A - s.B * sol.K), 1e-12);
  EXPECT_GT(spectralRadius(s.A), 1.0);  // the test system really needs the feedback
  // P is symmetric positive definite.
  EXPECT_LT(maxAbs(sol.P - sol.P.transpose()), 1e-14 * maxAbs(sol.P));
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix>(sol.P).eigenvalues().minCoeff(), 0.0);
}

TEST(SolveDare, CrossTermMatchesTransformedProblem) {
  // With u = v - R^-1 S x the cross term disappears: (A - B R^-1 S, B, Q - S' R^-1 S, R) has the
  // same P, and the gains differ by R^-1 S.
  const FourState s;
  const Matrix RinvS = s.R.ldlt().solve(s.S);
  const auto with_s = solveDare(s.A, s.B, s.Q, s.R, s.S);
  const auto transformed = solveDare(s.A - s.B * RinvS, s.B, s.Q - s.S.transpose() * RinvS, s.R);
  ASSERT_EQ(with_s.status, SolveStatus::Success);
  ASSERT_EQ(transformed.status, SolveStatus::Success);
  EXPECT_LT(maxAbs(with_s.P - transformed.P) / maxAbs(with_s.P), 1e-11);
  EXPECT_LT(maxAbs(with_s.K - (transformed.K + RinvS)), 1e-11);
  // And independently of the transformation: the recursion with the cross term in place.
  const Matrix P_ref = riccatiFixedPoint(s.A, s.B, s.Q, s.R, s.S);
  EXPECT_LT(maxAbs(with_s.P - P_ref) / maxAbs(P_ref), 1e-10);
  EXPECT_LT(dareResidual(s.A, s.B, s.Q, s.R, s.S, with_s.P), 1e-10);
  EXPECT_LT(spectralRadius(s.A - s.B * with_s.K), 1.0);
  // The cross term matters: ignoring it gives a different gain.
  EXPECT_GT(maxAbs(with_s.K - solveDare(s.A, s.B, s.Q, s.R).K), 1e-3);
}

TEST(SolveDare, RejectsMalformedInput) {
  const FourState s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solveDare(Matrix::Ones(4, 3), s.B, s.Q, s.R), octane::Error);  // A not square
  EXPECT_THROW(solveDare(s.A, Matrix::Ones(3, 2), s.Q, s.R), octane::Error);  // B rows
  EXPECT_THROW(solveDare(s.A, s.B, Matrix::Identity(3, 3), s.R), octane::Error);
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, Matrix::Identity(3, 3)), octane::Error);
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, s.R, Matrix::Zero(4, 2)), octane::Error);  // S shape
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, -s.R), octane::Error);                     // R < 0
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, Matrix::Zero(2, 2)), octane::Error);       // R = 0
  Matrix R_indef = s.R;
  R_indef(1, 1) = -0.1;
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, R_indef), octane::Error);
  Matrix A_nan = s.A;
  A_nan(2, 1) = nan;
  EXPECT_THROW(solveDare(A_nan, s.B, s.Q, s.R), octane::Error);
  Matrix Q_inf = s.Q;
  Q_inf(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(solveDare(s.A, s.B, Q_inf, s.R), octane::Error);
  Matrix S_nan = s.S;
  S_nan(0, 0) = nan;
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, s.R, S_nan), octane::Error);
  DareSettings bad;
  bad.max_iterations = 0;
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, s.R, bad), octane::Error);
  bad = {};
  bad.tolerance = -1.0;
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, s.R, bad), octane::Error);
}

TEST(SolveDare, RejectsWeightsThatAreNotSymmetricOrDefinite) {
  const FourState s;
  Matrix Q_asym = s.Q;
  Q_asym(0, 3) += 0.5;  // Cholesky would silently read only one triangle
  EXPECT_THROW(solveDare(s.A, s.B, Q_asym, s.R), octane::Error);
  Matrix R_asym = s.R;
  R_asym(0, 1) += 0.5;
  EXPECT_THROW(solveDare(s.A, s.B, s.Q, R_asym), octane::Error);
  Matrix Q_indef = s.Q;
  Q_indef(3, 3) = -0.5;
  try {
    solveDare(s.A, s.B, Q_indef, s.R);
    FAIL() << "indefinite Q accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("LQR: Q"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solveDare(Matrix(0, 0), Matrix(0, 1), Matrix(0, 0), scalar(1.0)), octane::Error);
  // Positive semi-definite (not definite) Q is fine.
  Matrix Q_psd = Matrix::Zero(4, 4);
  Q_psd(0, 0) = 1.0;
  const auto sol = solveDare(s.A, s.B, Q_psd, s.R);
  EXPECT_EQ(sol.status, SolveStatus::Success);
  EXPECT_LT(dareResidual(s.A, s.B, Q_psd, s.R, Matrix::Zero(2, 4), sol.P), 1e-10);
}

TEST(SolveDare, ReportsSystemsWithoutAStabilisingSolution) {
  const Matrix R = scalar(1.0);
  Matrix B(2, 1);
  B << 0.0, 1.0;
  // Uncontrolled unstable mode at 2: P diverges.
  Matrix A(2, 2);
  A << 2.0, 0.0, 0.0, 0.5;
  EXPECT_EQ(solveDare(A, B, Matrix::Identity(2, 2), R).status, SolveStatus::NumericalError);
  // Uncontrolled mode on the unit circle: P grows without bound, only linearly.
  A << 1.0, 0.0, 0.0, 0.5;
  EXPECT_EQ(solveDare(A, B, Matrix::Identity(2, 2), R).status, SolveStatus::MaxIterations);
  // Controllable, but the integrator is unweighted (Q = 0): the doubling converges to P = 0 and
  // K = 0, a solution of the DARE that leaves the mode at 1 in place, so it is not a success.
  const auto sol = solveDare(scalar(1.0), scalar(1.0), scalar(0.0), R);
  EXPECT_EQ(sol.status, SolveStatus::Infeasible);
  EXPECT_NEAR(sol.closed_loop_spectral_radius, 1.0, 1e-12);
  // The same integrator with a weight is fine, and the reported radius is the true one.
  const auto ok = solveDare(scalar(1.0), scalar(1.0), scalar(1.0), R);
  EXPECT_EQ(ok.status, SolveStatus::Success);
  EXPECT_NEAR(ok.closed_loop_spectral_radius, std::abs(1.0 - ok.K(0, 0)), 1e-15);
}

TEST(SolveDare, ReportsIterationLimit) {
  const FourState s;
  DareSettings one;
  one.max_iterations = 1;
  const auto sol = solveDare(s.A, s.B, s.Q, s.R, one);
  EXPECT_EQ(sol.status, SolveStatus::MaxIterations);
  EXPECT_EQ(sol.iterations, 1);
  EXPECT_GT(sol.residual, 1e-10);
}

// ---- finite horizon against the batch solution ------------------------------------------

// The N-step problem over U = (u_0..u_{N-1}) stacked as one dense quadratic:
//   J(x0, U) = x0' C x0 + 2 U' G x0 + U' H U  =>  U* = -H^-1 G x0,  J* = x0' (C - G' H^-1 G) x0,
// so the batch solution yields P_0 = C - G' H^-1 G and K_0 = the first nu rows of H^-1 G.
struct Batch {
  Matrix P0, K0;
};

Batch batchSolve(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
                 const Matrix& S, const Matrix& PN, int N) {
  const Eigen::Index nx = A.rows(), nu = B.cols();
  // x_k = Phi_k x0 + Gamma_k U for k = 0..N.
  std::vector<Matrix> Phi(static_cast<std::size_t>(N) + 1), Gamma(static_cast<std::size_t>(N) + 1);
  Phi[0] = Matrix::Identity(nx, nx);
  Gamma[0] = Matrix::Zero(nx, nu * N);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    Phi[i + 1] = A * Phi[i];
    Gamma[i + 1] = A * Gamma[i];
    Gamma[i + 1].middleCols(nu * k, nu) += B;
  }
  Matrix H = Matrix::Zero(nu * N, nu * N), G = Matrix::Zero(nu * N, nx), C = Matrix::Zero(nx, nx);
  for (int k = 0; k < N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    // Selector of u_k in U.
    Matrix E = Matrix::Zero(nu, nu * N);
    E.middleCols(nu * k, nu).setIdentity();
    H += Gamma[i].transpose() * Q * Gamma[i] + E.transpose() * R * E +
         E.transpose() * S * Gamma[i] + Gamma[i].transpose() * S.transpose() * E;
    G += Gamma[i].transpose() * Q * Phi[i] + E.transpose() * S * Phi[i];
    C += Phi[i].transpose() * Q * Phi[i];
  }
  const auto n = static_cast<std::size_t>(N);
  H += Gamma[n].transpose() * PN * Gamma[n];
  G += Gamma[n].transpose() * PN * Phi[n];
  C += Phi[n].transpose() * PN * Phi[n];
  const Matrix HinvG = H.ldlt().solve(G);
  return {C - G.transpose() * HinvG, HinvG.topRows(nu)};
}

TEST(SolveFiniteHorizonLqr, EveryStageMatchesTheBatchSolution) {
  const FourState s;
  Matrix PN = 2.0 * Matrix::Identity(4, 4);
  PN(2, 3) = PN(3, 2) = 0.5;
  const int N = 12;
  const auto fh = solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, PN, N);
  ASSERT_EQ(fh.P.size(), static_cast<std::size_t>(N) + 1);
  ASSERT_EQ(fh.K.size(), static_cast<std::size_t>(N));
  EXPECT_EQ(fh.P.back(), PN);
  Vector x0(4);
  x0 << 0.3, -1.0, 0.5, 2.0;
  // Stage k of the N-stage problem is stage 0 of the (N - k)-stage one (time invariance).
  for (int k = 0; k < N; ++k) {
    const Batch b = batchSolve(s.A, s.B, s.Q, s.R, s.S, PN, N - k);
    const Matrix& P = fh.P[static_cast<std::size_t>(k)];
    const Matrix& K = fh.K[static_cast<std::size_t>(k)];
    const double J = x0.dot(P * x0), J_batch = x0.dot(b.P0 * x0);
    EXPECT_NEAR(J, J_batch, 1e-9 * std::abs(J_batch)) << "stage " << k;
    EXPECT_LT(((K - b.K0) * x0).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, (b.K0 * x0).norm()))
        << "stage " << k;
    EXPECT_LT(maxAbs(P - b.P0) / maxAbs(b.P0), 1e-9) << "stage " << k;
    EXPECT_LT(maxAbs(K - b.K0) / maxAbs(b.K0), 1e-9) << "stage " << k;
  }
}

TEST(SolveFiniteHorizonLqr, LongHorizonConvergesToDare) {
  const FourState s;
  const auto dare = solveDare(s.A, s.B, s.Q, s.R, s.S);
  ASSERT_EQ(dare.status, SolveStatus::Success);
  double previous = INFINITY;
  for (int N : {5, 20, 80, 400}) {
    const auto fh = solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, Matrix::Zero(4, 4), N);
    const double gap = maxAbs(fh.K.front() - dare.K);
    EXPECT_LT(gap, previous) << "N=" << N;
    previous = gap;
  }
  EXPECT_LT(previous, 1e-10);
  const auto fh = solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, Matrix::Zero(4, 4), 400);
  EXPECT_LT(maxAbs(fh.P.front() - dare.P) / maxAbs(dare.P), 1e-10);
}

TEST(SolveFiniteHorizonLqr, RejectsMalformedInput) {
  const FourState s;
  const Matrix PN = Matrix::Identity(4, 4);
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, PN, 0), octane::Error);
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, Matrix::Identity(3, 3), 5),
               octane::Error);
  Matrix PN_nan = PN;
  PN_nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, PN_nan, 5), octane::Error);
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, s.B, s.Q, -s.R, s.S, PN, 5), octane::Error);
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, Matrix::Ones(4, 3), s.Q, s.R, s.S, PN, 5), octane::Error);
  // An indefinite terminal weight would make R + B' P B indefinite further down the recursion.
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, -PN, 5), octane::Error);
  Matrix PN_asym = PN;
  PN_asym(0, 1) = 0.3;
  EXPECT_THROW(solveFiniteHorizonLqr(s.A, s.B, s.Q, s.R, s.S, PN_asym, 5), octane::Error);
}

}  // namespace
