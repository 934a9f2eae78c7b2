#pragma once
/// @file
/// Re-solving a dumped problem (dump.hpp) with a chosen backend: `octane replay FILE
/// [--solver riccati|sparse-kkt|ipopt|nlopt]` (docs/reliability.md). Ipopt and NLopt (SLSQP)
/// take the QP as a general NLP (solvers::LtvQpNlp).

#include <string>
#include <string_view>

#include "octane/experiments/dump.hpp"

namespace octane::experiments {

enum class ReplayBackend { Riccati, SparseKkt, Ipopt, Nlopt };

/// "riccati", "sparse-kkt", "ipopt" or "nlopt"; anything else is an octane::Error naming --solver and the choices.
ReplayBackend parseReplayBackend(std::string_view name);
std::string_view toString(ReplayBackend backend) noexcept;

/// The outcome of one replay.
struct ReplayReport {
  std::string backend;  ///< the backend's name ("riccati_ipm", "sparse_kkt_ipm", "ipopt", ...)
  /// The NLP solver's own status ("Solve_Succeeded"); empty for the QP backends.
  std::string solver_status;
  SolveStatus status = SolveStatus::InvalidInput;
  int iterations = 0;
  double primal_residual = 0.0;
  double stationarity_residual = 0.0;
  double duality_gap = 0.0;
  double objective = 0.0;
  /// Max-norm of the difference between the replayed and the recorded x and u (infinity when
  /// either is not finite).
  double max_difference = 0.0;
  /// The constraint by name: the certificate's row when infeasible, else the row the solution
  /// violates most ("" when nothing is violated).
  std::string worst_row;
  double worst_violation = 0.0;
  solvers::QpResult result;

  /// The report as printed by `octane replay` (recorded against replayed).
  std::string text(const QpDump& dump) const;
};

/// Solves dump.qp with dump.settings on `backend`, from a cold start (warm_start off: the
/// recording solver's stored iterate is not part of the problem). Ipopt (exact Hessian) and
/// NLopt run with tolerances tightened to tol_primal of the dump; result then holds x and u
/// only, and iterations are the NLP solver's. A QP with a crossed bound pair cannot be written
/// as an NLP: octane::Error for ipopt and nlopt.
ReplayReport replayQp(const QpDump& dump, ReplayBackend backend);

}  // namespace octane::experiments
