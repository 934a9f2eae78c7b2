#pragma once
/// @file
/// Discrete-time Riccati equations for linear-quadratic regulation of x+ = A x + B u with stage
/// cost x^T Q x + u^T R u + 2 u^T S x (S optional, nu x nx).

#include <limits>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/core/types.hpp"

namespace octane::solvers {

struct DareSettings {
  int max_iterations = 100;  ///< doubling steps (each doubles the horizon covered)
  double tolerance = 1e-13;  ///< relative change of P between steps
  void validate() const;
};

struct DareResult {
  SolveStatus status = SolveStatus::Success;
  Matrix P;  ///< stabilising solution
  Matrix K;  ///< optimal gain, u = -K x
  int iterations = 0;
  double residual = 0.0;  ///< max-norm of the DARE residual, relative to max(1, |P|)
  /// Largest |eigenvalue| of A - B K (< 1 on success); NaN when P did not stay finite.
  double closed_loop_spectral_radius = std::numeric_limits<double>::quiet_NaN();
};

/// Infinite-horizon DARE  P = A^T P A - (A^T P B + S^T)(R + B^T P B)^-1 (B^T P A + S) + Q
/// by the structure-preserving doubling algorithm (quadratic convergence). Throws octane::Error
/// on malformed input (shapes, nx < 1, non-finite entries, Q not symmetric positive
/// semi-definite, R not symmetric positive definite). Status: Success only for the stabilising
/// solution (A - B K Schur stable); MaxIterations when the doubling did not converge (typically
/// an uncontrollable mode on the unit circle); NumericalError when P diverged (typically (A, B)
/// not stabilisable); Infeasible when it converged to a non-stabilising solution (an unobservable
/// mode of (Q, A) on the unit circle).
DareResult solveDare(const MatrixCRef& A, const MatrixCRef& B, const MatrixCRef& Q,
                     const MatrixCRef& R, const MatrixCRef& S, const DareSettings& settings = {});
DareResult solveDare(const MatrixCRef& A, const MatrixCRef& B, const MatrixCRef& Q,
                     const MatrixCRef& R, const DareSettings& settings = {});

struct FiniteHorizonLqr {
  std::vector<Matrix> P;  ///< cost-to-go P_0..P_N (P_N = terminal weight)
  std::vector<Matrix> K;  ///< gains K_0..K_{N-1}, u_k = -K_k x_k
};

/// Backward Riccati recursion over N stages with terminal weight P_N (symmetric positive
/// semi-definite). Throws octane::Error on malformed input, as solveDare, or N < 1.
FiniteHorizonLqr solveFiniteHorizonLqr(const MatrixCRef& A, const MatrixCRef& B,
                                       const MatrixCRef& Q, const MatrixCRef& R,
                                       const MatrixCRef& S, const MatrixCRef& P_N, int N);

}  // namespace octane::solvers
