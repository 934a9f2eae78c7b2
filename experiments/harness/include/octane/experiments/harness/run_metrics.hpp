#pragma once
/// @file
/// Metrics of one closed-loop run: input RMS/peak per input, tracking error RMS/peak per state
/// and in norm, compute-time statistics, solver statuses and iterations, input-bound violations.
///
/// Every metric is also available as a named value (RunMetrics::named()): a stable key such as
/// "u_rms.force" or "compute_p99", a label and a unit. Comparison tables select columns by key,
/// and later analyses add their own (contact wrenches, grasp forces) to RunMetrics::extra.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/experiments/harness/metrics.hpp"
#include "octane/experiments/harness/runner.hpp"

namespace octane::experiments {

/// One scalar metric: key (what tables select), label and unit (what tables print).
struct NamedValue {
  std::string key;
  std::string label;
  std::string unit;
  double value = 0.0;
};

/// RMS and peak of one signal.
struct SignalMetrics {
  std::string name;
  std::string unit;
  double rms = 0.0;
  double peak = 0.0;
};

struct IterationStatistics {
  double mean = 0.0;
  int max = 0;
  long total = 0;
};

/// Violations of input bounds lower <= u <= upper over a run.
struct BoundViolations {
  int count = 0;              ///< number of (step, input) pairs outside the bounds
  double worst_excess = 0.0;  ///< largest distance outside a bound
  std::string worst_input;    ///< the input where it happened ("" if none)
};

/// What computeMetrics needs beyond the record. Empty units are allowed.
struct MetricOptions {
  std::vector<std::string> state_units;  ///< size nx or empty
  std::vector<std::string> input_units;  ///< size nu or empty
  std::optional<Vector> input_lower;     ///< bounds, size nu (use -inf / +inf for none)
  std::optional<Vector> input_upper;
  /// Absolute tolerance before a value counts as outside a bound (allows round-off).
  double bound_tolerance = 1e-9;
  void validate(int nx, int nu) const;
};

struct RunMetrics {
  std::string name;                          ///< the run (controller) name
  std::vector<SignalMetrics> inputs;         ///< per input u_i over the N steps
  std::vector<SignalMetrics> tracking;       ///< per state, x_i - x_ref_i over the N+1 samples
  SignalMetrics tracking_norm;               ///< ||x - x_ref||_2 over the N+1 samples
  Vector final_error;                        ///< x_N - x_ref(t_N)
  OrderStatistics compute_time;              ///< seconds, wall clock of computeInput
  std::map<SolveStatus, int> status_counts;  ///< only statuses that occurred
  int failures = 0;                          ///< steps whose status was not Success
  /// Steps where a non-finite measured state, reference or controller output was replaced by the
  /// controller boundary's fallback (Controller::computeInput), each kind and in total.
  int non_finite_state = 0;
  int non_finite_reference = 0;
  int non_finite_output = 0;
  bool plant_failed = false;       ///< the plant failed: the run ended early (RunRecord::end)
  bool controller_failed = false;  ///< the controller threw: the run ended early
  /// No step's status was Success (and the run has at least one step): a failed run.
  bool failed_every_sample = false;
  double completed_time = 0.0;  ///< s, the time the run reached
  IterationStatistics iterations;
  std::optional<BoundViolations> bounds;  ///< present when bounds were given
  std::vector<NamedValue> extra;          ///< domain metrics added by later analyses

  /// Every metric as a named value, in a stable order. Keys:
  /// u_rms.<input>, u_peak.<input>, e_rms.<state>, e_peak.<state>, e_final.<state>,
  /// e_norm_rms, e_norm_peak, e_norm_final, compute_median, compute_p99, compute_max (microseconds, "us"),
  /// failures, non_finite_steps, non_finite.state, non_finite.reference, non_finite.output,
  /// plant_failed, controller_failed, failed_every_sample (0 or 1), completed_time (s), status.<status>, iterations_mean, iterations_max, bound_violations,
  /// bound_worst_excess (when bounds were given), then the extra values.
  std::vector<NamedValue> named() const;
};

/// Throws octane::Error if options do not fit the record.
RunMetrics computeMetrics(const RunRecord& record, const MetricOptions& options = {});

}  // namespace octane::experiments
