#pragma once
/// @file
/// Closed-loop runs: every dt the controller computes an input from the measured state (its wall
/// time measured with steady_clock around the call), then the plant advances one sample with that
/// input held. Everything a run records is sized when the runner is built, so the loop itself
/// never allocates:
/// @code
///   experiments::ClosedLoopRunner runner(plant, controller, reference, {5.0, 0.01, x0});
///   const experiments::RunRecord& run = runner.run();   // run.x.col(k) is x(t_k)
/// @endcode

#include <string>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/core/reference.hpp"
#include "octane/core/types.hpp"
#include "octane/experiments/harness/plant.hpp"

namespace octane::experiments {

/// Length, sample time and initial state of one closed-loop run.
struct RunSettings {
  double duration = 10.0;  ///< s; must be a whole number of samples
  double dt = 0.01;        ///< s, sample (and control) period
  Vector x0;               ///< initial state, size nx
  /// Throws octane::Error naming the field: duration and dt positive and finite, dt <= duration,
  /// duration a whole multiple of dt (to 1e-9 relative), x0 finite.
  void validate() const;
  /// Number of control steps N = duration / dt (after validate()).
  int steps() const;
};

/// How a run ended.
enum class RunEnd {
  Completed,    ///< every sample was simulated
  PlantFailed,  ///< the plant failed (CVODE error, non-finite state): the record stops before it
  /// The controller threw (an octane::Error or any std::exception from computeInput): the record
  /// stops at the sample it was asked about, and the other runs of an experiment go on.
  ControllerFailed,
};
/// "completed", "plant_failed", "controller_failed".
const char* toString(RunEnd end) noexcept;

/// Everything recorded during one run. Samples k = 0..N: t_k = k dt, state x_k and reference
/// x_ref(t_k); steps k = 0..N-1: input u_k held over [t_k, t_k+1), u_ref(t_k), the controller's
/// statistics and the wall-clock time of computeInput.
struct RunRecord {
  std::string controller;                ///< controller name
  std::vector<std::string> state_names;  ///< size nx
  std::vector<std::string> input_names;  ///< size nu
  double dt = 0.0;
  Vector t;                            ///< N+1
  Matrix x;                            ///< nx x (N+1), the plant's true state
  Matrix x_measured;                   ///< nx x (N+1), what the controller saw (Plant::measure)
  Matrix x_ref;                        ///< nx x (N+1)
  Matrix u;                            ///< nu x N, commanded by the controller
  Matrix u_applied;                    ///< nu x N, applied by the plant (after saturation)
  Matrix u_ref;                        ///< nu x N
  std::vector<ControllerStats> stats;  ///< N
  Vector compute_time;                 ///< N, seconds
  RunEnd end = RunEnd::Completed;
  /// Why the run ended early (names the controller, the time and the plant's error); "" when
  /// completed.
  std::string end_message;

  int steps() const noexcept { return static_cast<int>(u.cols()); }
  int nx() const noexcept { return static_cast<int>(x.rows()); }
  int nu() const noexcept { return static_cast<int>(u.rows()); }
};

/// Notified during a run (progress bars, logging). Implementations must not allocate in
/// onStep(): it is called from inside the control loop.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void onStart(const std::string& /*controller*/, int /*steps*/) {}
  /// After step k (1..N) has been applied to the plant.
  virtual void onStep(int /*k*/, int /*steps*/) {}
  virtual void onFinish(const RunRecord& /*record*/) {}
};

class ClosedLoopRunner {
 public:
  /// Borrows plant, controller and reference (they must outlive the runner) and sizes all
  /// storage. Throws octane::Error on invalid settings or mismatched dimensions.
  ClosedLoopRunner(Plant& plant, Controller& controller, const ReferenceTrajectory& reference,
                   RunSettings settings);

  /// Resets plant and controller and runs from x0 over the whole duration. Each step the
  /// controller gets the measured state (Plant::measure), the plant its compute time
  /// (Plant::noteComputeTime) and the input. A controller reporting a failure status keeps
  /// running, and the status is recorded; a non-finite state, reference or controller output is
  /// replaced by Controller::computeInput's fallback (status Fallback). When the controller
  /// throws, the run ends there: the record keeps the samples up to and including the one the
  /// controller was asked about and the steps before it, end = RunEnd::ControllerFailed and
  /// end_message names the controller, the time and the exception's message. An exception from
  /// the observer (an interrupt) propagates. When the plant
  /// fails (octane::Error from its step, e.g. CVODE's, or a non-finite state) the run ends there:
  /// the record is cut to the samples before the failing step, end = RunEnd::PlantFailed and
  /// end_message names the controller, the time and the error.
  /// Does not allocate on the success path; repeated calls reuse the same storage (a run after
  /// one that ended early sizes it again).
  const RunRecord& run(RunObserver* observer = nullptr);

  const RunRecord& record() const noexcept { return record_; }
  const RunSettings& settings() const noexcept { return settings_; }

 private:
  Plant* plant_;
  Controller* controller_;
  const ReferenceTrajectory* reference_;
  RunSettings settings_;
  RunRecord record_;
  Vector u_ref_final_;
  void size();
  void endEarly(int k, RunEnd end, const std::exception& failure);
};

/// One closed-loop run; the record is returned by value (convenient outside hot code).
RunRecord runClosedLoop(Plant& plant, Controller& controller, const ReferenceTrajectory& reference,
                        const RunSettings& settings, RunObserver* observer = nullptr);

}  // namespace octane::experiments
