#pragma once
/// @file
/// The controller interface of the closed-loop harness: an input from time, measured state and
/// reference, plus the controller's own statistics for that sample.

#include <string>
#include <string_view>

#include "octane/core/reference.hpp"
#include "octane/core/types.hpp"

namespace octane {

/// Outcome of one solve or control step, shared by controllers and solver backends.
enum class SolveStatus {
  Success,           ///< converged to the requested tolerance
  MaxIterations,     ///< iteration cap reached; result is the last iterate
  Infeasible,        ///< the problem was detected infeasible
  NumericalError,    ///< factorisation failure, NaN, or similar
  InvalidInput,      ///< the problem data was rejected
  Fallback,          ///< the primary method failed and a documented fallback produced the input
};

/// Short stable name ("success", "max_iterations", ...) used in logs, tables and files.
std::string_view toString(SolveStatus status) noexcept;

/// Time spent per part of one control step, in seconds. Parts a controller does not measure stay 0.
struct TimingBreakdown {
  double model = 0.0;        ///< model evaluations (values)
  double derivatives = 0.0;  ///< model derivatives
  double solver = 0.0;       ///< QP/NLP/linear solves
  double integrator = 0.0;   ///< numerical integration inside the controller
};

/// What a controller reports for one sample. The runner measures wall-clock compute time itself.
struct ControllerStats {
  SolveStatus status = SolveStatus::Success;
  int iterations = 0;
  double residual = 0.0;  ///< final residual or optimality measure, controller-defined
  TimingBreakdown timing;
};

class Controller {
 public:
  virtual ~Controller() = default;

  const std::string& name() const noexcept { return name_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }

  /// Called once before a run (clears warm starts and internal state).
  void reset(double t0, const VectorCRef& x0);
  /// Computes the input to hold over [t, t + dt). Checks sizes and finiteness of x, and that the
  /// controller produced a finite u (otherwise octane::Error naming the controller).
  void computeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                    VectorRef u, ControllerStats& stats);

 protected:
  Controller(std::string name, int nx, int nu);
  virtual void doReset(double t0, const VectorCRef& x0) = 0;
  virtual void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                              VectorRef u, ControllerStats& stats) = 0;

 private:
  std::string name_;
  int nx_;
  int nu_;
};

}  // namespace octane
