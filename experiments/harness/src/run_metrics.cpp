#include "octane/experiments/harness/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::experiments {

void MetricOptions::validate(int nx, int nu) const {
  if (!state_units.empty()) {
    requireSize("metric options state_units", static_cast<Eigen::Index>(state_units.size()), nx);
  }
  if (!input_units.empty()) {
    requireSize("metric options input_units", static_cast<Eigen::Index>(input_units.size()), nu);
  }
  if (input_lower.has_value() != input_upper.has_value()) {
    throw Error("metric options: input_lower and input_upper must be given together");
  }
  if (input_lower) {
    requireSize("metric options input_lower", input_lower->size(), nu);
    requireSize("metric options input_upper", input_upper->size(), nu);
    for (Eigen::Index i = 0; i < nu; ++i) {
      if (std::isnan((*input_lower)[i]) || std::isnan((*input_upper)[i]) ||
          (*input_lower)[i] > (*input_upper)[i]) {
        throw Error("metric options: input bounds [" + std::to_string(i) +
                    "]: expected lower <= upper (no NaN), got [" + formatNumber((*input_lower)[i]) +
                    ", " + formatNumber((*input_upper)[i]) + "]");
      }
    }
  }
  if (!(bound_tolerance >= 0.0) || !std::isfinite(bound_tolerance)) {
    throw Error("metric options bound_tolerance: expected a finite value >= 0, got " +
                formatNumber(bound_tolerance));
  }
}

RunMetrics computeMetrics(const RunRecord& record, const MetricOptions& options) {
  const int nx = record.nx();
  const int nu = record.nu();
  const int n = record.steps();
  options.validate(nx, nu);
  requireSize("run record state_names", static_cast<Eigen::Index>(record.state_names.size()), nx);
  requireSize("run record input_names", static_cast<Eigen::Index>(record.input_names.size()), nu);

  RunMetrics m;
  m.name = record.controller;
  for (int i = 0; i < nu; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const Vector row = record.u.row(i).transpose();
    m.inputs.push_back({record.input_names[ui],
                        options.input_units.empty() ? "" : options.input_units[ui], rms(row),
                        peak(row)});
  }
  const Matrix error = record.x - record.x_ref;
  for (int i = 0; i < nx; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Vector row = error.row(i).transpose();
    m.tracking.push_back({record.state_names[si],
                          options.state_units.empty() ? "" : options.state_units[si], rms(row),
                          peak(row)});
  }
  const Vector norms = error.colwise().norm().transpose();
  m.tracking_norm = {"||x - x_ref||", "", rms(norms), peak(norms)};
  m.final_error = error.col(error.cols() - 1);

  m.compute_time = orderStatistics(
      std::vector<double>(record.compute_time.data(), record.compute_time.data() + n));

  long total_iterations = 0;
  for (const auto& s : record.stats) {
    ++m.status_counts[s.status];
    if (s.status != SolveStatus::Success) ++m.failures;
    m.non_finite_state += s.non_finite == NonFinite::State;
    m.non_finite_reference += s.non_finite == NonFinite::Reference;
    m.non_finite_output += s.non_finite == NonFinite::Output;
    total_iterations += s.iterations;
    m.iterations.max = std::max(m.iterations.max, s.iterations);
  }
  m.plant_failed = record.end == RunEnd::PlantFailed;
  m.controller_failed = record.end == RunEnd::ControllerFailed;
  m.failed_every_sample =
      !record.stats.empty() && m.failures == static_cast<int>(record.stats.size());
  m.completed_time = record.t.size() > 0 ? record.t[record.t.size() - 1] : 0.0;
  m.iterations.total = total_iterations;
  m.iterations.mean = n > 0 ? static_cast<double>(total_iterations) / n : 0.0;

  if (options.input_lower) {
    BoundViolations b;
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < nu; ++i) {
        const double u = record.u(i, k);
        const double excess =
            std::max((*options.input_lower)[i] - u, u - (*options.input_upper)[i]);
        if (excess > options.bound_tolerance) {
          ++b.count;
          if (excess > b.worst_excess) {
            b.worst_excess = excess;
            b.worst_input = record.input_names[static_cast<std::size_t>(i)];
          }
        }
      }
    }
    m.bounds = b;
  }
  return m;
}

std::vector<NamedValue> RunMetrics::named() const {
  std::vector<NamedValue> v;
  for (const auto& s : inputs) v.push_back({"u_rms." + s.name, "RMS " + s.name, s.unit, s.rms});
  for (const auto& s : inputs) v.push_back({"u_peak." + s.name, "peak " + s.name, s.unit, s.peak});
  for (const auto& s : tracking) {
    v.push_back({"e_rms." + s.name, "RMS error " + s.name, s.unit, s.rms});
  }
  for (const auto& s : tracking) {
    v.push_back({"e_peak." + s.name, "peak error " + s.name + " (incl. t=0)", s.unit, s.peak});
  }
  for (std::size_t i = 0; i < tracking.size() && static_cast<Eigen::Index>(i) < final_error.size();
       ++i) {
    v.push_back({"e_final." + tracking[i].name, "final error " + tracking[i].name, tracking[i].unit,
                 final_error[static_cast<Eigen::Index>(i)]});
  }
  v.push_back({"e_norm_rms", "RMS error norm", "", tracking_norm.rms});
  v.push_back({"e_norm_peak", "peak error norm (incl. t=0)", "", tracking_norm.peak});
  v.push_back({"e_norm_final", "final error norm", "", final_error.norm()});
  v.push_back({"compute_median", "compute median", "us", 1e6 * compute_time.median});
  v.push_back({"compute_p99", "compute p99", "us", 1e6 * compute_time.p99});
  v.push_back({"compute_max", "compute max", "us", 1e6 * compute_time.max});
  v.push_back({"failures", "failed steps", "", static_cast<double>(failures)});
  v.push_back({"non_finite_steps", "non-finite steps", "",
               static_cast<double>(non_finite_state + non_finite_reference + non_finite_output)});
  v.push_back({"non_finite.state", "non-finite state", "", static_cast<double>(non_finite_state)});
  v.push_back({"non_finite.reference", "non-finite reference", "",
               static_cast<double>(non_finite_reference)});
  v.push_back(
      {"non_finite.output", "non-finite output", "", static_cast<double>(non_finite_output)});
  v.push_back({"plant_failed", "plant failed", "", plant_failed ? 1.0 : 0.0});
  v.push_back({"controller_failed", "controller failed", "", controller_failed ? 1.0 : 0.0});
  v.push_back({"failed_every_sample", "no sample succeeded", "", failed_every_sample ? 1.0 : 0.0});
  v.push_back({"completed_time", "time reached", "s", completed_time});
  for (const auto& [status, count] : status_counts) {
    const std::string s(toString(status));
    v.push_back({"status." + s, "steps " + s, "", static_cast<double>(count)});
  }
  v.push_back({"iterations_mean", "mean iterations", "", iterations.mean});
  v.push_back({"iterations_max", "max iterations", "", static_cast<double>(iterations.max)});
  if (bounds) {
    v.push_back(
        {"bound_violations", "commanded bound violations", "", static_cast<double>(bounds->count)});
    v.push_back({"bound_worst_excess", "worst commanded bound excess", "", bounds->worst_excess});
  }
  v.insert(v.end(), extra.begin(), extra.end());
  return v;
}

}  // namespace octane::experiments
