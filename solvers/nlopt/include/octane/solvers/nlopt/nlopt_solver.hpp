#pragma once
/// @file
/// NLopt behind octane's NLP interface: SLSQP for small dense NLPs with gradients, COBYLA
/// (derivative-free) for experiment-level tuning such as choosing cost weights.
///
/// Constraint rows are handed to NLopt as one vector equality constraint (rows with
/// lower == upper) and one vector inequality constraint; a two-sided row becomes two inequality
/// rows (lower - g <= 0 and g - upper <= 0). The Jacobian is scattered from the problem's pattern
/// into NLopt's dense row-major array, so the adapter is meant for problems with up to a few
/// hundred variables. The initial guess is projected onto the variable bounds first.
///
/// Statuses. NLopt does not detect infeasibility; the adapter decides it: whenever NLopt stops
/// on a convergence test or a failure and the final iterate violates a bound or constraint by
/// more than NloptSettings::feasibility_tolerance, the result is SolveStatus::Infeasible
/// (meaning "no feasible point found": locally infeasible, not a certificate) and solver_status
/// names NLopt's code and the worst row. Otherwise: NLOPT_SUCCESS, NLOPT_STOPVAL_REACHED,
/// NLOPT_FTOL_REACHED, NLOPT_XTOL_REACHED -> Success; NLOPT_MAXEVAL_REACHED,
/// NLOPT_MAXTIME_REACHED -> MaxIterations (feasible or not); NLOPT_ROUNDOFF_LIMITED,
/// NLOPT_FAILURE, NLOPT_OUT_OF_MEMORY -> NumericalError; NLOPT_INVALID_ARGS -> InvalidInput.
///
/// NLopt returns no multipliers. With estimate_multipliers on (and SLSQP, whose problems have
/// derivatives), the adapter estimates them at
/// the final iterate by least squares on the stationarity condition over the active set (rows
/// and bounds within active_tolerance), in the convention of nlp.hpp.

#include <limits>
#include <string>
#include <vector>

#include "octane/core/nlp.hpp"

namespace octane::solvers {

enum class NloptAlgorithm {
  Slsqp,   ///< NLOPT_LD_SLSQP: sequential quadratic programming, gradients, dense
  Cobyla,  ///< NLOPT_LN_COBYLA: derivative-free, linear approximations, handles constraints
};

/// Every algorithm name NLopt knows ("LD_SLSQP", "LD_MMA", "LN_COBYLA", "GN_ISRES", ...), in
/// NLopt's order; empty in a build without NLopt.
std::vector<std::string> nloptAlgorithmNames();

/// Whether this build has NLopt. Without it (Debian's libnlopt-cxx-dev missing at configure
/// time, or -DOCTANE_WITH_NLOPT=OFF) octane::nlopt is a stub with the same interface: settings
/// validate as usual, and constructing an NloptSolver throws octane::Error("NloptSolver: NLopt is
/// not available in this build of octane ..."), so an experiment file asking for solver =
/// "nlopt" fails at load with that message.
bool nloptAvailable() noexcept;

struct NloptSettings {
  NloptAlgorithm algorithm = NloptAlgorithm::Slsqp;
  /// Any NLopt algorithm by its NLopt name without the "NLOPT_" prefix ("LD_MMA", "LD_CCSAQ",
  /// "LN_COBYLA", "AUGLAG", ...); empty (the default): `algorithm`. validate() rejects an
  /// unknown name, naming it; an algorithm that cannot take the problem's constraints fails at
  /// solve() with NLopt's own refusal named in the octane::Error.
  std::string algorithm_name;
  double relative_x_tolerance = 1e-10;  ///< nlopt_set_xtol_rel (0 disables)
  double relative_f_tolerance = 1e-12;  ///< nlopt_set_ftol_rel (0 disables)
  double absolute_x_tolerance = 0.0;    ///< nlopt_set_xtol_abs1 (0 disables)
  double absolute_f_tolerance = 0.0;    ///< nlopt_set_ftol_abs (0 disables)
  /// nlopt_set_stopval: stop once the objective is <= this value (-inf disables).
  double stop_value = -std::numeric_limits<double>::infinity();
  double constraint_tolerance = 1e-10;  ///< tolerance NLopt applies to each constraint row
  double feasibility_tolerance = 1e-6;  ///< above this final violation: Infeasible
  int max_evaluations = 2000;           ///< nlopt_set_maxeval (objective evaluations, >= 1)
  double max_time = 0.0;                ///< nlopt_set_maxtime in seconds; 0 = no limit
  /// First step of derivative-free algorithms (nlopt_set_initial_step1); 0 = NLopt's choice.
  double initial_step = 0.0;
  bool estimate_multipliers = true;
  double active_tolerance = 1e-6;  ///< a row or bound this close counts as active

  /// Throws octane::Error naming the field and what was expected.
  void validate() const;
};

class NloptSolver final : public NlpSolver {
 public:
  explicit NloptSolver(const NloptSettings& settings = {});
  const NloptSettings& settings() const noexcept { return settings_; }

 protected:
  void doSolve(NlpProblem& problem, NlpResult& result) override;

 private:
  NloptSettings settings_;
};

}  // namespace octane::solvers
