#pragma once
/// @file
/// The hook through which a controller hands the problems its solver was given to the harness
/// (dumps for replay, docs/reliability.md). Formulations call it on a failed solve and on the
/// samples wantsSample() selects; a concrete observer also derives from the problem-specific
/// interfaces (solvers::QpObserver for the structured QP), which a formulation finds with one
/// dynamic_cast when the observer is attached, never per sample.

namespace octane {

class SolveObserver {
 public:
  virtual ~SolveObserver() = default;
  /// Whether the problem of `sample` (the controller's sample count since its last reset) is
  /// wanted even when it was solved. Called on every sample: must not allocate.
  virtual bool wantsSample(int sample) const noexcept = 0;

 protected:
  SolveObserver() = default;
  SolveObserver(const SolveObserver&) = default;
  SolveObserver& operator=(const SolveObserver&) = default;
};

}  // namespace octane
