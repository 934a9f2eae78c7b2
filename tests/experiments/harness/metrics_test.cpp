#include "octane/experiments/harness/run_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "octane/core/error.hpp"

namespace octane::experiments {
namespace {

/// A record with hand-made signals: N = 4 steps, nx = 2, nu = 1.
RunRecord knownRecord() {
  RunRecord r;
  r.controller = "known";
  r.state_names = {"p", "v"};
  r.input_names = {"force"};
  r.dt = 0.5;
  r.t = Vector::LinSpaced(5, 0.0, 2.0);
  r.x = Matrix::Zero(2, 5);
  r.x.row(0) << 3.0, 0.0, 0.0, 0.0, 4.0;  // error in p only, norms 3, 0, 0, 0, 4
  r.x_ref = Matrix::Zero(2, 5);
  r.u = Matrix::Zero(1, 4);
  r.u << 1.0, -1.0, 1.0, -3.0;
  r.u_ref = Matrix::Zero(1, 4);
  r.stats.resize(4);
  r.stats[1].status = SolveStatus::MaxIterations;
  r.stats[1].iterations = 10;
  r.stats[2].iterations = 2;
  r.compute_time.resize(4);
  r.compute_time << 4e-3, 1e-3, 3e-3, 2e-3;
  return r;
}

TEST(Metrics, RmsPeakAndQuantilesOfKnownSignals) {
  Vector v(4);
  v << 1.0, -1.0, 1.0, -1.0;
  EXPECT_DOUBLE_EQ(rms(v), 1.0);
  EXPECT_DOUBLE_EQ(peak(v), 1.0);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.25), 2.0);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0}, 0.5), 1.5);
}

TEST(RunMetrics, KnownRecord) {
  const RunMetrics m = computeMetrics(knownRecord());
  ASSERT_EQ(m.inputs.size(), 1u);
  EXPECT_DOUBLE_EQ(m.inputs[0].rms, std::sqrt(12.0 / 4.0));
  EXPECT_DOUBLE_EQ(m.inputs[0].peak, 3.0);
  EXPECT_DOUBLE_EQ(m.tracking[0].rms, std::sqrt(25.0 / 5.0));
  EXPECT_DOUBLE_EQ(m.tracking[0].peak, 4.0);
  EXPECT_DOUBLE_EQ(m.tracking[1].peak, 0.0);
  EXPECT_DOUBLE_EQ(m.tracking_norm.rms, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(m.final_error[0], 4.0);
  EXPECT_DOUBLE_EQ(m.compute_time.median, 2.5e-3);
  EXPECT_DOUBLE_EQ(m.compute_time.max, 4e-3);
  EXPECT_NEAR(m.compute_time.p99, 3.97e-3, 1e-15);
  EXPECT_EQ(m.failures, 1);
  EXPECT_EQ(m.status_counts.at(SolveStatus::Success), 3);
  EXPECT_EQ(m.status_counts.at(SolveStatus::MaxIterations), 1);
  EXPECT_EQ(m.iterations.max, 10);
  EXPECT_DOUBLE_EQ(m.iterations.mean, 3.0);
  EXPECT_FALSE(m.bounds.has_value());
}

TEST(RunMetrics, InputBoundViolations) {
  MetricOptions o;
  o.input_lower = Vector::Constant(1, -2.0);
  o.input_upper = Vector::Constant(1, 0.5);
  const RunMetrics m = computeMetrics(knownRecord(), o);
  ASSERT_TRUE(m.bounds.has_value());
  EXPECT_EQ(m.bounds->count, 3);  // 1.0, 1.0 above 0.5; -3.0 below -2
  EXPECT_DOUBLE_EQ(m.bounds->worst_excess, 1.0);
  EXPECT_EQ(m.bounds->worst_input, "force");
  o.input_upper = Vector::Constant(1, std::numeric_limits<double>::infinity());
  o.input_lower = Vector::Constant(1, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(computeMetrics(knownRecord(), o).bounds->count, 0);
}

TEST(RunMetrics, NamedValuesHaveStableKeysAndUnits) {
  MetricOptions o;
  o.state_units = {"m", "m/s"};
  o.input_units = {"N"};
  RunMetrics m = computeMetrics(knownRecord(), o);
  m.extra.push_back({"contact_peak", "peak contact force", "N", 7.0});
  const auto named = m.named();
  auto find = [&](const std::string& key) -> const NamedValue* {
    for (const auto& v : named) {
      if (v.key == key) return &v;
    }
    return nullptr;
  };
  ASSERT_NE(find("u_rms.force"), nullptr);
  EXPECT_EQ(find("u_rms.force")->unit, "N");
  EXPECT_DOUBLE_EQ(find("u_peak.force")->value, 3.0);
  EXPECT_EQ(find("e_peak.p")->unit, "m");
  // Tables show compute times in microseconds: allocation takes us, NMPC ms.
  EXPECT_DOUBLE_EQ(find("compute_max")->value, 4000.0);
  EXPECT_EQ(find("compute_max")->unit, "us");
  EXPECT_DOUBLE_EQ(find("status.max_iterations")->value, 1.0);
  EXPECT_DOUBLE_EQ(find("failures")->value, 1.0);
  EXPECT_DOUBLE_EQ(find("contact_peak")->value, 7.0);
  EXPECT_EQ(find("bound_violations"), nullptr);
}

TEST(RunMetrics, RejectsOptionsThatDoNotFit) {
  MetricOptions o;
  o.input_units = {"N", "N"};
  EXPECT_THROW(computeMetrics(knownRecord(), o), Error);
  MetricOptions b;
  b.input_lower = Vector::Constant(1, 1.0);
  EXPECT_THROW(computeMetrics(knownRecord(), b), Error);
  b.input_upper = Vector::Constant(1, 0.0);
  EXPECT_THROW(computeMetrics(knownRecord(), b), Error);
}

}  // namespace
}  // namespace octane::experiments
