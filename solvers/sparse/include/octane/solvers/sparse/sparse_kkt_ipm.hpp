#pragma once
/// @file
/// The second LTV-MPC QP backend: the same interior-point method as RiccatiIpmSolver, with each
/// Newton step solved through the sparse symmetric KKT matrix of the whole horizon, factorised
/// by CHOLMOD (SuiteSparse). Meant for comparison and checking; the Riccati backend is the one
/// for the control loop.
///
/// The KKT matrix [H + delta I, Aeq^T; Aeq, -delta I] is quasi-definite for delta > 0, so its
/// LDL^T factorisation exists for any symmetric ordering: its sparsity pattern is built once at
/// construction, the fill-reducing ordering (AMD) and symbolic analysis are computed once, and
/// each IPM iteration only refills values and refactorises numerically (simplicial LDL^T).
/// Iterative refinement against the unregularised matrix removes the effect of delta.

#include <memory>
#include <string_view>

#include "octane/solvers/qp/interior_point.hpp"
#include "octane/solvers/qp/qp_solver.hpp"

namespace octane::solvers {

/// Whether this build has SuiteSparse. Without it (Debian's libsuitesparse-dev missing at
/// configure time, or -DOCTANE_WITH_SUITESPARSE=OFF) octane::sparse is a stub with the same
/// interface: sparseKktIpmSolverFactory() and constructing a SparseKktIpmSolver or a
/// SparseKktNewtonSolver throw octane::Error("sparse-KKT QP solver (sparse_kkt_ipm): SuiteSparse
/// is not available in this build of octane ..."), so an experiment file asking for qp_solver =
/// "sparse_kkt" fails at load with that message, and `octane replay --solver sparse-kkt` with it.
bool suiteSparseAvailable() noexcept;

/// Newton steps by a sparse LDL^T of the full KKT matrix (CHOLMOD).
class SparseKktNewtonSolver final : public NewtonStepSolver {
 public:
  /// Builds the KKT pattern and its symbolic factorisation for these dimensions.
  SparseKktNewtonSolver(const LtvQpDimensions& dims, double regularization, int refinement_steps);
  ~SparseKktNewtonSolver() override;
  SparseKktNewtonSolver(const SparseKktNewtonSolver&) = delete;
  SparseKktNewtonSolver& operator=(const SparseKktNewtonSolver&) = delete;

  bool factor(const LtvQp& qp, const NewtonSystem& system) override;
  bool solve(const LtvQp& qp, const NewtonSystem& system, NewtonStep& step) override;

  void setRegularization(double regularization, int refinement_steps);
  /// Size of the KKT matrix and stored nonzeros of its upper triangle.
  long dimension() const noexcept;
  long nonzeros() const noexcept;
  /// Nonzeros of the factor L (fill-in included).
  long factorNonzeros() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Interior-point QP solver with sparse-KKT Newton steps.
class SparseKktIpmSolver final : public LtvQpSolver {
 public:
  explicit SparseKktIpmSolver(const LtvQpDimensions& dims, const QpSettings& settings = {});
  std::string_view name() const noexcept override { return "sparse_kkt_ipm"; }
  const SparseKktNewtonSolver& kkt() const noexcept { return kkt_; }

 private:
  void doSolve(const LtvQp& qp, QpResult& result) override;
  void doResetWarmStart() override { engine_.resetWarmStart(); }
  void doShiftWarmStart() override { engine_.shiftWarmStart(); }

  InteriorPointEngine engine_;
  SparseKktNewtonSolver kkt_;
};

/// A factory of SparseKktIpmSolver, for the formulations that take an LtvQpSolverFactory.
LtvQpSolverFactory sparseKktIpmSolverFactory();

}  // namespace octane::solvers
