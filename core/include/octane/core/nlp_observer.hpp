#pragma once
/// @file
/// What a controller hands over about one NLP solve (for dumps and replay, docs/reliability.md),
/// and the interface through which a controller re-solves a recorded sample.
///
/// An NLP is functions, not matrices, so a dump of one cannot hold "the problem" as numbers
/// alone: it holds what makes this sample's NLP out of the controller's transcription (the
/// measured state, the references at the nodes), the exact start the solver was given (primal
/// guess and multipliers), the bounds as solved, and the outcome. A replay rebuilds the
/// controller from its experiment and re-solves that sample (NlpSampleReplay).

#include <string_view>

#include "octane/core/nlp.hpp"
#include "octane/core/solve_observer.hpp"
#include "octane/core/types.hpp"

namespace octane {

/// One NLP solve of a controller, borrowed for the duration of the onNlpSolve call.
struct NlpSolveRecord {
  std::string_view controller;  ///< the controller that solved it
  int sample = 0;               ///< the controller's sample count since its last reset
  double t = 0.0;               ///< the sample's time, s
  VectorCRef state;             ///< the measured state the NLP starts from
  MatrixCRef x_ref;             ///< the state reference at the nodes, nx x N+1
  MatrixCRef u_ref;             ///< the input reference at the nodes, nu x N
  std::string_view solver;      ///< NlpSolver::name() of the solver that ran
  bool warm = false;            ///< the warm solver, from the shifted previous solution
  const NlpProblem& problem;    ///< as solved: bounds, names, sizes
  VectorCRef initial_guess;     ///< the primal start, size n
  /// The multipliers the solver was handed (a warm start's; zero on a cold sample).
  VectorCRef lambda0;
  VectorCRef z_lower0;
  VectorCRef z_upper0;
  const NlpResult& result;  ///< what the solver returned
};

class NlpObserver : public virtual SolveObserver {
 public:
  /// May allocate and throw (it runs on failures and requested samples only).
  virtual void onNlpSolve(const NlpSolveRecord& record) = 0;
};

/// A recorded NLP sample, as a replay hands it back to the controller.
struct NlpSampleInput {
  double t = 0.0;
  Vector state;
  Matrix x_ref;
  Matrix u_ref;
  bool warm = false;
  Vector initial_guess;
  Vector lambda0;
  Vector z_lower0;
  Vector z_upper0;
};

/// A controller whose samples solve an NLP, able to solve one recorded sample again.
class NlpSampleReplay {
 public:
  virtual ~NlpSampleReplay() = default;
  /// Sets up the sample's NLP exactly as recorded (state, references, initial guess) and solves
  /// it with `solver`, or with the controller's own solver of that sample (the warm one when
  /// in.warm) when solver is null. result's multipliers are set to in's first, so a solver that
  /// warm-starts starts from them. Leaves the controller's closed-loop state (its warm start)
  /// as it was. octane::Error when in does not fit the NLP.
  virtual void resolveSample(const NlpSampleInput& in, NlpSolver* solver, NlpResult& result) = 0;
  /// The NLP the last resolveSample solved (its bounds and constraint names).
  virtual const NlpProblem& sampleProblem() const = 0;

 protected:
  NlpSampleReplay() = default;
  NlpSampleReplay(const NlpSampleReplay&) = default;
  NlpSampleReplay& operator=(const NlpSampleReplay&) = default;
};

}  // namespace octane
