#pragma once
/// @file
/// The primary LTV-MPC QP backend: interior point with every Newton step solved by a backward
/// Riccati recursion over the stages (cost linear in N, O(N (4 nx^3 + 6 nx^2 nu + 4 nx nu^2 +
/// nu^3/3)) per factorisation; docs/qp.md has the full count).

#include <string_view>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "octane/solvers/qp/interior_point.hpp"
#include "octane/solvers/qp/qp_solver.hpp"

namespace octane::solvers {

/// Riccati recursion for NewtonSystem.
///
/// Without stage equalities it runs in square-root form: with P_{k+1} = L L^T, one Cholesky of
/// the stage matrix [Huu Hux; Hux^T Hxx] + (L^T [B A])^T (L^T [B A]) yields the Cholesky factor
/// of Huu, the gain and the Cholesky factor of P_k at once (as HPIPM does). This needs every P_k
/// positive definite; when a factorisation meets a singular P_k (e.g. a zero terminal weight on
/// some states) the recursion falls back to the classic form P_k = Hxx - Hux^T Huu^-1 Hux.
/// Stages with equalities solve the stage KKT system [Huu F^T; F 0] by LU (F must have full row
/// rank), in the classic form. The square-root form's products and Cholesky factorisations run
/// on OpenBLAS (octane/solvers/blas/dense_kernels.hpp), which uses the CPU's vector units
/// (AVX2, AVX-512) in the portable build too.
class RiccatiNewtonSolver final : public NewtonStepSolver {
 public:
  explicit RiccatiNewtonSolver(const LtvQpDimensions& dims);
  bool factor(const LtvQp& qp, const NewtonSystem& system) override;
  bool solve(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step) override;
  /// The square-root form's backward solve runs inside the factorisation's loop, stage by stage.
  bool factorAndSolve(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step) override;

  /// Flops of one factor() call for these dimensions (the count documented in docs/qp.md):
  /// the square-root form when ne == 0, the classic form otherwise.
  static double factorFlops(const LtvQpDimensions& dims);
  /// Whether the last factor() used the square-root form.
  bool usedSquareRoot() const noexcept { return square_root_; }

 private:
  /// With step, each stage's backward solve follows its factorisation, then the forward pass.
  bool factorSquareRoot(const LtvQp& qp, const NewtonSystem& system, NewtonStep* step);
  void backwardSquareRoot(const LtvQp& qp, const NewtonSystem& system, int k);
  bool forwardSquareRoot(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step);
  /// The block whose lower triangle is the Cholesky factor of P_k, k >= 1 (square-root form):
  /// the state block of stage k's factor, or P_N's factor.
  Eigen::Block<const Matrix> factorOfP(int k) const;
  bool factorClassic(const LtvQp& qp, const NewtonSystem& system);
  bool solveSquareRoot(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step);
  bool solveClassic(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step);

  bool square_root_ = false;
  // Square-root form: Cholesky factors (lower triangles; the strictly upper parts are scratch)
  // of P_N and of each stage matrix, u first. The kernels are OpenBLAS' (octane/solvers/blas).
  Matrix factor_N_;
  std::vector<Matrix> factor_W_;
  Matrix M_;
  Matrix l_;  // Luu^-1 hu per stage, nu x N

  LtvQpDimensions d_;
  std::vector<Matrix> P_;    // cost-to-go Hessians P_0..P_N
  std::vector<Matrix> K_;    // feedback gains, du = K dx + k
  std::vector<Matrix> Knu_;  // equality multiplier gains (ne > 0)
  std::vector<Matrix> UX_;   // Hux + Huu K of stages with equalities
  std::vector<Eigen::LLT<Matrix>> llt_;
  std::vector<Eigen::PartialPivLU<Matrix>> lu_;
  Matrix PA_, PB_, Hxx_, Hux_, Huu_, kkt_, kkt_rhs_, kkt_sol_;
  Matrix p_;    // cost-to-go gradients, nx x N+1
  Matrix k_;    // feedforward, nu x N
  Matrix knu_;  // ne x N
  Vector tx_, hx_, hu_, tu_, rhs_e_, sol_e_;
};

/// Interior-point QP solver with Riccati Newton steps; the backend for the control loop.
class RiccatiIpmSolver final : public LtvQpSolver {
 public:
  explicit RiccatiIpmSolver(const LtvQpDimensions& dims, const QpSettings& settings = {});
  std::string_view name() const noexcept override { return "riccati_ipm"; }

 private:
  void doSolve(const LtvQp& qp, QpResult& result) override;
  void doResetWarmStart() override { engine_.resetWarmStart(); }
  void doShiftWarmStart() override { engine_.shiftWarmStart(); }

  InteriorPointEngine engine_;
  RiccatiNewtonSolver riccati_;
};

/// A factory of RiccatiIpmSolver: the default backend of the formulations that take an
/// LtvQpSolverFactory.
LtvQpSolverFactory riccatiIpmSolverFactory();

}  // namespace octane::solvers
