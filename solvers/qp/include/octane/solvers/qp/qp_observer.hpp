#pragma once
/// @file
/// What a formulation hands over about one structured-QP solve (for dumps and replay): the
/// problem exactly as the backend was given it, its settings and its outcome. The formulation
/// calls QpObserver::onQpSolve on a failed solve and on the samples SolveObserver::wantsSample
/// selects; nothing is copied or formatted otherwise.

#include <string_view>

#include "octane/core/solve_observer.hpp"
#include "octane/solvers/qp/ltv_qp.hpp"
#include "octane/solvers/qp/qp_solver.hpp"

namespace octane::solvers {

/// One QP solve, borrowed for the duration of the onQpSolve call.
struct QpSolveRecord {
  std::string_view controller;  ///< the controller that built the QP
  int sample = 0;               ///< the controller's sample count since its last reset
  double t = 0.0;               ///< the sample's time, s
  int iteration = 0;            ///< the QP's number within the sample (0 = first)
  /// Whether the solve started from the solver's stored iterate. A replay always starts cold
  /// (the stored iterate is the solver's internal state, not part of the problem).
  bool warm_started = false;
  std::string_view backend;  ///< LtvQpSolver::name()
  const LtvQp* qp = nullptr;
  const QpSettings* settings = nullptr;
  const QpResult* result = nullptr;
  std::string_view detail;  ///< the failure detail by row name ("" on success)
};

class QpObserver : public virtual SolveObserver {
 public:
  /// May allocate and throw (it runs on failures and requested samples only).
  virtual void onQpSolve(const QpSolveRecord& record) = 0;
};

}  // namespace octane::solvers
