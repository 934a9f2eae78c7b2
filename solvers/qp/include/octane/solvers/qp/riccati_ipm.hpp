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

/// Riccati recursion for NewtonSystem. Stages with equalities solve the stage KKT system
/// [Huu F^T; F 0] by LU (F must have full row rank); other stages use a Cholesky of Huu.
class RiccatiNewtonSolver final : public NewtonStepSolver {
 public:
  explicit RiccatiNewtonSolver(const LtvQpDimensions& dims);
  bool factor(const LtvQp& qp, const NewtonSystem& system) override;
  bool solve(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step) override;

  /// Flops of one factor() call for these dimensions (the count documented in docs/qp.md).
  static double factorFlops(const LtvQpDimensions& dims);

 private:
  LtvQpDimensions d_;
  std::vector<Matrix> P_;   // cost-to-go Hessians P_0..P_N
  std::vector<Matrix> K_;   // feedback gains, du = K dx + k
  std::vector<Matrix> Knu_;  // equality multiplier gains (ne > 0)
  std::vector<Matrix> UX_;   // Hux + Huu K of stages with equalities
  std::vector<Eigen::LLT<Matrix>> llt_;
  std::vector<Eigen::PartialPivLU<Matrix>> lu_;
  Matrix PA_, PB_, Hxx_, Hux_, Huu_, kkt_, kkt_rhs_, kkt_sol_;
  Matrix p_;   // cost-to-go gradients, nx x N+1
  Matrix k_;   // feedforward, nu x N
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

}  // namespace octane::solvers
