#pragma once
/// @file
/// Re-solving a dumped problem (dump.hpp) with a chosen backend: `octane replay FILE
/// [--solver riccati|sparse-kkt|ipopt|nlopt]` (docs/reliability.md). Ipopt and NLopt (SLSQP)
/// take a QP as a general NLP (solvers::LtvQpNlp); an NLP dump is re-solved by its controller,
/// rebuilt from the experiment the dump embeds.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "octane/experiments/records/dump.hpp"
#include "octane/experiments/harness/registry.hpp"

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

/// The outcome of one NLP replay.
struct NlpReplayReport {
  std::string solver;         ///< the solver that re-solved it ("ipopt")
  std::string solver_status;  ///< its own status ("Maximum_Iterations_Exceeded")
  SolveStatus status = SolveStatus::InvalidInput;
  int iterations = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;
  std::string worst_violation;  ///< the constraint the final iterate violates most, by name
  /// Max-norm of replayed - recorded final iterate (infinity when either is not finite).
  double max_difference = 0.0;
  /// Max-norm of the difference between the rebuilt NLP's bounds and the recorded ones (0 when
  /// the experiment rebuilds the same problem; infinities compare equal).
  double bounds_difference = 0.0;
  NlpResult result;

  /// The report as printed by `octane replay` (recorded against replayed).
  std::string text(const NlpDump& dump) const;
};

/// Re-solves a dumped NLP sample: loads the experiment embedded in the dump (its TOML text,
/// under its recorded file name so that relative paths resolve as they did) with `registry`,
/// takes the controller of the recorded name and has it solve the sample from the recorded
/// start (NlpSampleReplay). backend: null for the controller's own solver of that sample (the
/// replay then repeats the recorded solve), or Ipopt (exact Hessian where the NLP has one,
/// tolerance 1e-8, cold) or Nlopt (SLSQP). octane::Error when the dump has no embedded
/// experiment, the controller is missing or solves no NLP, the rebuilt NLP differs in size,
/// or backend is a QP backend.
NlpReplayReport replayNlp(const NlpDump& dump, const ExperimentRegistry& registry,
                          const ReplayBackend* backend = nullptr);

/// `octane replay FILE [--solver NAME]`: reads the dump in `file` (a QP or an NLP dump, by its
/// format), re-solves it with `solver` ("" for the default: riccati for a QP, the controller's
/// own solver for an NLP) and returns the report's text. Errors as the readers and replays.
std::string replayDumpFile(const std::filesystem::path& file, const std::string& solver,
                           const ExperimentRegistry& registry);

/// The plug-ins the experiment embedded in a dump names (its `plugins`, absolute paths; empty
/// for a QP dump or an experiment without plug-ins): `octane replay` loads them before it
/// rebuilds the controller. Errors as the readers.
std::vector<std::filesystem::path> dumpPluginPaths(const std::filesystem::path& file);

}  // namespace octane::experiments
