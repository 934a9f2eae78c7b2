#pragma once
/// @file
/// The generic reference types of experiment files, for any model (docs/experiments.md,
/// "References"): "waypoints" (times with states and optionally inputs: linear, cubic Hermite or
/// minimum-jerk), "csv" (a time-indexed file with a column per state and input name), "step",
/// "sinusoid" and "optimal" (the open-loop optimum of the run by direct multiple shooting and
/// Ipopt, solved once at load). The classes they build are core's (octane/core/
/// trajectory_reference.hpp); this file reads the keys and files.

#include <string>

#include "octane/core/dynamics.hpp"
#include "octane/core/types.hpp"
#include "octane/experiments/harness/registry.hpp"

namespace octane::experiments {

/// Limits of what a [reference] may ask for (docs/reliability.md, "Limits of input files").
inline constexpr std::uintmax_t kMaxReferenceFileSize = 4u << 20;  ///< bytes of a csv reference
inline constexpr int kMaxReferenceRows = 100000;                   ///< data rows of a csv reference
inline constexpr int kMaxFeedForwardSamples = 100000;              ///< inverse-dynamics grid points
inline constexpr int kMaxOptimalIntervals = 2000;  ///< DMS intervals of an optimal reference

/// Registers waypoints, csv, step, sinusoid and optimal.
void addReferenceTypes(ExperimentRegistry& registry);

/// The open-loop problem of the "optimal" reference: from x_start, min sum_k 1/2 |x_k - x|_Q^2 +
/// 1/2 |u_k - u|_R^2 + 1/2 |x_N - x|_{Q_N}^2 over `intervals` intervals of duration / intervals,
/// inputs held over each, subject to the model's input and state limits.
struct OpenLoopSettings {
  Vector x_start, x_goal, u_goal;
  Vector q, r, q_terminal;
  double duration = 1.0;
  int intervals = 100;
  std::string integrator = "rk4";  ///< "rk4" | "cvodes"
  int rk4_substeps = 1;
  std::string hessian = "finite_difference";  ///< | "gauss_newton" | "limited_memory"
  double tolerance = 1e-8;
  int max_iterations = 500;
  Vector input_lower, input_upper, state_lower, state_upper;  ///< empty: none
};

struct OpenLoopOptimum {
  Matrix X;  ///< nx x (intervals + 1)
  Matrix U;  ///< nu x intervals
  double objective = 0.0;
  double dt = 0.0;  ///< interval length
  bool success = false;
  std::string solver_status;  ///< Ipopt's
  int iterations = 0;
};

/// Solves the problem once with Ipopt, starting from the straight line x_start -> x_goal with u
/// held at u_goal. Throws octane::Error for invalid settings; a failed solve is reported in the
/// result (success false, Ipopt's status).
OpenLoopOptimum solveOpenLoopOptimum(const ContinuousDynamics& model, const OpenLoopSettings& s);

}  // namespace octane::experiments
