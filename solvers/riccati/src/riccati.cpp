#include "octane/solvers/riccati/riccati.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <string>

#include "octane/core/error.hpp"

namespace octane::solvers {

void DareSettings::validate() const {
  if (max_iterations < 1) {
    throw Error("DARE settings: max_iterations must be >= 1, got " +
                std::to_string(max_iterations));
  }
  requirePositive("DARE settings: tolerance", tolerance);
}

namespace {

// Symmetric to rounding, relative to the largest entry. Non-symmetric weights are refused rather
// than silently read through one triangle (Cholesky and LDLT only look at the lower one).
void requireSymmetric(const std::string& what, const MatrixCRef& W) {
  const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  if ((W - W.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw Error(what + ": expected a symmetric matrix");
  }
}

void requirePositiveSemiDefinite(const std::string& what, const MatrixCRef& W) {
  requireSymmetric(what, W);
  const Matrix sym = 0.5 * (W + W.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix> eig(sym, Eigen::EigenvaluesOnly);
  const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  if (eig.eigenvalues().minCoeff() < -1e-12 * scale) {
    throw Error(what + ": expected a positive semi-definite matrix (smallest eigenvalue " +
                formatNumber(eig.eigenvalues().minCoeff()) + ")");
  }
}

void checkLqrData(const MatrixCRef& A, const MatrixCRef& B, const MatrixCRef& Q,
                  const MatrixCRef& R, const MatrixCRef& S) {
  const Eigen::Index nx = A.rows();
  const Eigen::Index nu = B.cols();
  if (nx < 1) throw Error("LQR: A must have at least one row (nx >= 1)");
  requireShape("LQR: A", A, nx, nx);
  requireShape("LQR: B", B, nx, nu);
  requireShape("LQR: Q", Q, nx, nx);
  requireShape("LQR: R", R, nu, nu);
  requireShape("LQR: S", S, nu, nx);
  requireFinite("LQR: A", A);
  requireFinite("LQR: B", B);
  requireFinite("LQR: Q", Q);
  requireFinite("LQR: R", R);
  requireFinite("LQR: S", S);
  requirePositiveSemiDefinite("LQR: Q", Q);
  requireSymmetric("LQR: R", R);
  Eigen::LLT<Matrix> llt(R);
  if (llt.info() != Eigen::Success) throw Error("LQR: R must be symmetric positive definite");
}

double dareResidual(const MatrixCRef& A, const MatrixCRef& B, const MatrixCRef& Q,
                    const MatrixCRef& R, const MatrixCRef& S, const Matrix& P) {
  const Matrix BtPA_S = B.transpose() * P * A + S;
  const Matrix Rbar = R + B.transpose() * P * B;
  const Matrix res = A.transpose() * P * A - P - BtPA_S.transpose() * Rbar.ldlt().solve(BtPA_S) + Q;
  return res.cwiseAbs().maxCoeff() / std::max(1.0, P.cwiseAbs().maxCoeff());
}

}  // namespace

DareResult solveDare(const MatrixCRef& A, const MatrixCRef& B, const MatrixCRef& Q,
                     const MatrixCRef& R, const MatrixCRef& S, const DareSettings& settings) {
  settings.validate();
  checkLqrData(A, B, Q, R, S);
  const Eigen::Index nx = A.rows();
  // Remove the cross term: u = v - R^-1 S x gives (A - B R^-1 S, B, Q - S^T R^-1 S, R).
  Eigen::LLT<Matrix> Rllt(R);
  const Matrix RinvS = Rllt.solve(S);
  Matrix Ak = A - B * RinvS;
  Matrix Gk = B * Rllt.solve(B.transpose());
  Matrix Hk = Q - S.transpose() * RinvS;
  const Matrix I = Matrix::Identity(nx, nx);

  DareResult result;
  result.status = SolveStatus::MaxIterations;
  for (int it = 1; it <= settings.max_iterations; ++it) {
    Eigen::PartialPivLU<Matrix> W(I + Gk * Hk);
    const Matrix WinvA = W.solve(Ak);
    const Matrix WinvG = W.solve(Gk);
    const Matrix Hnext = Hk + Ak.transpose() * Hk * WinvA;
    Gk = Gk + Ak * WinvG * Ak.transpose();
    Ak = Ak * WinvA;
    const double change =
        (Hnext - Hk).cwiseAbs().maxCoeff() / std::max(1.0, Hnext.cwiseAbs().maxCoeff());
    Hk = 0.5 * (Hnext + Hnext.transpose());
    Gk = 0.5 * (Gk + Gk.transpose());
    result.iterations = it;
    if (!Hk.allFinite()) {
      result.status = SolveStatus::NumericalError;
      break;
    }
    if (change <= settings.tolerance) {
      result.status = SolveStatus::Success;
      break;
    }
  }
  result.P = Hk;
  const Matrix Rbar = R + B.transpose() * Hk * B;
  result.K = Rbar.ldlt().solve(B.transpose() * Hk * A + S);
  result.residual = Hk.allFinite() ? dareResidual(A, B, Q, R, S, Hk) : INFINITY;
  if (Hk.allFinite() && result.K.allFinite()) {
    const Matrix closed_loop = A - B * result.K;
    result.closed_loop_spectral_radius =
        Eigen::EigenSolver<Matrix>(closed_loop, false).eigenvalues().cwiseAbs().maxCoeff();
    // A converged doubling iteration can still land on a non-stabilising solution when (Q, A) has
    // an unobservable mode on the unit circle; such a P must not be reported as a success.
    if (result.status == SolveStatus::Success && !(result.closed_loop_spectral_radius < 1.0)) {
      result.status = SolveStatus::Infeasible;
    }
  }
  return result;
}

DareResult solveDare(const MatrixCRef& A, const MatrixCRef& B, const MatrixCRef& Q,
                     const MatrixCRef& R, const DareSettings& settings) {
  return solveDare(A, B, Q, R, Matrix::Zero(B.cols(), A.rows()), settings);
}

FiniteHorizonLqr solveFiniteHorizonLqr(const MatrixCRef& A, const MatrixCRef& B,
                                       const MatrixCRef& Q, const MatrixCRef& R,
                                       const MatrixCRef& S, const MatrixCRef& P_N, int N) {
  checkLqrData(A, B, Q, R, S);
  requireShape("LQR: terminal weight P_N", P_N, A.rows(), A.rows());
  requireFinite("LQR: terminal weight P_N", P_N);
  // With Q and P_N positive semi-definite and R positive definite every R + B' P B below is
  // positive definite, so the recursion cannot break down.
  requirePositiveSemiDefinite("LQR: terminal weight P_N", P_N);
  if (N < 1) throw Error("LQR: horizon N must be >= 1, got " + std::to_string(N));
  FiniteHorizonLqr out;
  out.P.resize(static_cast<std::size_t>(N) + 1);
  out.K.resize(static_cast<std::size_t>(N));
  out.P[static_cast<std::size_t>(N)] = P_N;
  for (int k = N - 1; k >= 0; --k) {
    const Matrix& Pn = out.P[static_cast<std::size_t>(k) + 1];
    const Matrix Rbar = R + B.transpose() * Pn * B;
    const Matrix BtPA_S = B.transpose() * Pn * A + S;
    Matrix K = Rbar.ldlt().solve(BtPA_S);
    Matrix P = Q + A.transpose() * Pn * A - BtPA_S.transpose() * K;
    out.P[static_cast<std::size_t>(k)] = 0.5 * (P + P.transpose());
    out.K[static_cast<std::size_t>(k)] = std::move(K);
  }
  return out;
}

}  // namespace octane::solvers
