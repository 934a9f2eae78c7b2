#pragma once
/// @file
/// Progress of long runs on stderr, and stopping them cleanly on SIGINT/SIGTERM: the observer
/// `octane run` attaches to every run.

#include <chrono>
#include <string>

#include "octane/experiments/harness/runner.hpp"

namespace octane::experiments {

/// Makes SIGINT and SIGTERM request a stop (interruptRequested()) instead of ending the process,
/// so that the running step finishes and the results written so far stay consistent.
void installInterruptHandler();
/// Whether SIGINT or SIGTERM arrived since installInterruptHandler().
bool interruptRequested() noexcept;

/// A bar when stderr is a terminal (at most ten times a second, once a run has taken longer than
/// half a second), otherwise one line every `interval` seconds (a Slurm or CI log). A requested
/// interrupt ends the run at the next step with octane::Error "interrupted at step k of n".
/// A run cut short by its plant is reported even when disabled. onStep() never allocates: it
/// runs inside the control loop.
class ProgressReporter final : public RunObserver {
 public:
  ProgressReporter(bool enabled, double interval);

  void onStart(const std::string& controller, int steps) override;
  void onStep(int k, int steps) override;
  void onFinish(const RunRecord& record) override;

 private:
  using Clock = std::chrono::steady_clock;
  void draw(int k, int steps) const;

  bool enabled_;
  bool tty_;
  double interval_;
  std::string name_;
  int steps_ = 0;
  Clock::time_point start_;
  Clock::time_point last_draw_;
  bool drawn_ = false;
};

}  // namespace octane::experiments
