#pragma once
/// @file
/// Nonlinear MPC by direct multiple shooting: MultipleShootingController solves the
/// MultipleShootingNlp of an OptimalControlProblem each sample with any NlpSolver, warm-started
/// from the shifted previous solution, and replays recorded samples (NlpSampleReplay).

#include <memory>
#include <string>

#include "octane/core/controller.hpp"
#include "octane/core/integrator.hpp"
#include "octane/core/nlp.hpp"
#include "octane/core/nlp_observer.hpp"
#include "octane/core/problem.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"

namespace octane::formulations {

/// Nonlinear MPC by multiple shooting with any NlpSolver: each sample fixes x_0 to the
/// measurement, sets the NLP's references from the harness reference at t + k dt, warm-starts
/// from the shifted previous solution (and multipliers) and applies u_0. Fixed final time only.
/// Solver settings (tolerances, iteration limits, the warm solver's barrier start) are the
/// solvers' own: e.g. octane::solvers::makeIpoptMpcSolvers() for the Ipopt pair.
/// ControllerStats: the NLP's status, iterations and final constraint violation (residual); a
/// sample that does not succeed carries the solver's status and the constraint the final
/// iterate violates most, by name, in its detail ("continuity 3->4 [pole angle] ...").
/// With an NlpObserver attached (setSolveObserver), a failed sample and the samples the
/// observer wants are handed over (NlpSolveRecord); resolveSample() solves one again.
struct MultipleShootingMpcSettings {
  MultipleShootingSettings shooting;
  bool warm_start = true;  ///< shift and warm-start (otherwise every sample is cold)
  /// Throws octane::Error naming the field (free_final_time must be false).
  void validate() const;
};

class MultipleShootingController final : public Controller, public NlpSampleReplay {
 public:
  /// Borrows ocp (it must outlive the controller) and never modifies it, so one problem may
  /// serve several controllers. Owns the solvers: solver solves the cold samples (the first,
  /// and any after a failed one) and, when warm_solver is null, the warm ones too; warm_solver,
  /// when given, solves the warm-started samples. integrator as for MultipleShootingNlp (empty:
  /// RK4, one step per interval). Throws octane::Error for a null solver or bad settings.
  MultipleShootingController(std::string name, const OptimalControlProblem& ocp,
                             std::unique_ptr<NlpSolver> solver,
                             const MultipleShootingMpcSettings& settings = {},
                             IntegratorFactory integrator = {},
                             std::unique_ptr<NlpSolver> warm_solver = nullptr);
  ~MultipleShootingController() override;

  /// The NLP (for setting an initial trajectory before the first sample, or inspection).
  MultipleShootingNlp& nlp() noexcept { return *nlp_; }
  /// The last solve's full result.
  const NlpResult& lastResult() const noexcept { return result_; }

  NlpSampleReplay* nlpSampleReplay() noexcept override { return this; }
  /// Solves a recorded sample on a separate copy of the NLP (the closed loop's is untouched).
  void resolveSample(const NlpSampleInput& in, NlpSolver* solver, NlpResult& result) override;
  const NlpProblem& sampleProblem() const override;

 protected:
  void doSetSolveObserver(SolveObserver* observer) override;
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  const OptimalControlProblem* ocp_;
  MultipleShootingMpcSettings settings_;
  std::unique_ptr<MultipleShootingNlp> nlp_;
  std::unique_ptr<NlpSolver> cold_;
  std::unique_ptr<NlpSolver> warm_;  // null: cold_ solves the warm samples too
  IntegratorFactory integrator_;
  NlpResult result_;
  // Dumps: the observer, the sample count and the start of the sample (copied before each solve
  // only while an observer is attached; sized once, no allocation).
  SolveObserver* observer_ = nullptr;
  NlpObserver* nlp_observer_ = nullptr;
  int sample_ = 0;
  Vector guess0_, lambda0_, z_lower0_, z_upper0_;
  std::unique_ptr<MultipleShootingNlp> replay_nlp_;  // resolveSample's own NLP
  bool have_previous_ = false;
  Matrix x_ref_;
  Matrix u_ref_;
  Vector u_unused_;  // the reference's input at t + N dt (not a node of the NLP)
};

}  // namespace octane::formulations
