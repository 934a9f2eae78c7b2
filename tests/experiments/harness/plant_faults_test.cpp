// Faults between controller and plant (FaultyPlant), on the exact double integrator of
// test_plants.hpp: every check compares against the hand-computed plant.
#include "octane/experiments/harness/plant_faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "test_plants.hpp"

namespace octane::experiments {
namespace {

using test::ExactDoubleIntegrator;
using test::TestFeedback;

RunSettings settings(double duration = 1.0, double dt = 0.1) {
  Vector x0(2);
  x0 << 1.0, 0.0;
  return RunSettings{duration, dt, x0};
}

Vector limits(double v) { return Vector::Constant(1, v); }

ActuatorFault fault(ActuatorFault::Kind kind, double time) {
  ActuatorFault f;
  f.kind = kind;
  f.time = time;
  return f;
}

TEST(FaultyPlant, WithoutFaultsItIsTheInnerPlantBitForBit) {
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ExactDoubleIntegrator nominal;
  TestFeedback c1;
  const RunRecord a = runClosedLoop(nominal, c1, reference, settings());
  ExactDoubleIntegrator inner;
  PlantFaults none;
  none.latency = 0.0;
  none.noise_std = Vector::Zero(2);
  EXPECT_FALSE(none.any());
  FaultyPlant faulty(inner, none);
  TestFeedback c2;
  const RunRecord b = runClosedLoop(faulty, c2, reference, settings());
  EXPECT_TRUE(a.x == b.x);
  EXPECT_TRUE(a.u == b.u);
  EXPECT_TRUE(a.u_applied == b.u_applied);
  EXPECT_TRUE(b.x_measured == b.x);
}

TEST(FaultyPlant, LostActuatorAppliesZeroFromItsTimeOn) {
  ExactDoubleIntegrator inner;
  PlantFaults faults;
  faults.actuators.push_back(fault(ActuatorFault::Kind::Lost, 0.5));
  FaultyPlant plant(inner, faults);
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  for (int k = 0; k < r.steps(); ++k) {
    if (r.t[k] < 0.5) {
      EXPECT_EQ(r.u_applied(0, k), r.u(0, k)) << k;
    } else {
      EXPECT_NE(r.u(0, k), 0.0) << k;
      EXPECT_EQ(r.u_applied(0, k), 0.0) << k;
      EXPECT_DOUBLE_EQ(r.x(1, k + 1), r.x(1, k)) << k;  // no force: the velocity is constant
    }
  }
}

TEST(FaultyPlant, StuckActuatorHoldsTheValueAppliedBeforeItsTime) {
  ExactDoubleIntegrator inner;
  PlantFaults faults;
  faults.actuators.push_back(fault(ActuatorFault::Kind::Stuck, 0.3));
  FaultyPlant plant(inner, faults);
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  const double stuck = r.u_applied(0, 2);  // applied over [0.2, 0.3)
  for (int k = 3; k < r.steps(); ++k) {
    EXPECT_EQ(r.u_applied(0, k), stuck) << k;
    EXPECT_NE(r.u(0, k), stuck) << k;  // the controller asks for something else
    EXPECT_DOUBLE_EQ(r.x(1, k + 1), r.x(1, k) + 0.1 * stuck) << k;
  }
  // An explicit value instead.
  faults.actuators[0].value = -0.25;
  ExactDoubleIntegrator inner2;
  FaultyPlant plant2(inner2, faults);
  const RunRecord r2 = runClosedLoop(plant2, controller, reference, settings());
  for (int k = 3; k < r2.steps(); ++k) EXPECT_EQ(r2.u_applied(0, k), -0.25) << k;
}

TEST(FaultyPlant, ReducedLimitScalesOrSetsTheSaturation) {
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  TestFeedback controller;  // asks for -2 at t = 0
  PlantFaults faults;
  ActuatorFault limit = fault(ActuatorFault::Kind::Limit, 0.0);
  limit.scale = 0.25;
  faults.actuators.push_back(limit);
  ExactDoubleIntegrator inner;
  FaultyPlant scaled(inner, faults, limits(-4.0), limits(4.0));  // nominal limits +-4
  RunRecord r = runClosedLoop(scaled, controller, reference, settings());
  EXPECT_DOUBLE_EQ(r.u(0, 0), -2.0);
  EXPECT_DOUBLE_EQ(r.u_applied(0, 0), -1.0);
  EXPECT_LE(r.u_applied.cwiseAbs().maxCoeff(), 1.0);
  faults.actuators[0].lower = -0.5;
  faults.actuators[0].upper = 2.0;
  ExactDoubleIntegrator inner2;
  FaultyPlant set(inner2, faults);  // explicit limits need no nominal ones
  r = runClosedLoop(set, controller, reference, settings());
  EXPECT_DOUBLE_EQ(r.u_applied(0, 0), -0.5);
  EXPECT_GE(r.u_applied.minCoeff(), -0.5);
  // By scale, the model must have limits.
  faults.actuators[0].lower.reset();
  faults.actuators[0].upper.reset();
  ExactDoubleIntegrator inner3;
  EXPECT_THROW(FaultyPlant(inner3, faults), Error);
}

TEST(FaultyPlant, SeededNoiseIsReproducibleAndHasTheConfiguredDeviation) {
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  PlantFaults faults;
  faults.noise_std = Vector(2);
  faults.noise_std << 0.02, 0.0;
  faults.bias = Vector(2);
  faults.bias << 0.0, 0.1;
  faults.seed = 42;
  ExactDoubleIntegrator inner;
  FaultyPlant plant(inner, faults);
  TestFeedback controller;
  ClosedLoopRunner runner(plant, controller, reference, settings(100.0, 0.01));
  const RunRecord first = runner.run();
  const Matrix noise = first.x_measured - first.x;
  const Eigen::Index n = noise.cols();
  const double mean = noise.row(0).mean();
  const double std = std::sqrt((noise.row(0).array() - mean).square().sum() / (n - 1));
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.02 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(std, 0.02, 0.02 * 0.05);  // 10001 samples: the sample std within 5%
  EXPECT_TRUE((noise.row(1).array() - 0.1).abs().maxCoeff() < 1e-12);  // bias only
  // The true state is recorded, and the controller saw the measured one.
  EXPECT_GT(noise.row(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(first.u(0, 0), -2.0 * first.x_measured(0, 0) - 3.0 * first.x_measured(1, 0));
  // Same seed, same run; another seed, another noise.
  const Matrix x_first = first.x;
  const RunRecord& again = runner.run();
  EXPECT_TRUE(again.x == x_first);
  faults.seed = 43;
  ExactDoubleIntegrator inner2;
  FaultyPlant other(inner2, faults);
  TestFeedback controller2;
  const RunRecord r2 = runClosedLoop(other, controller2, reference, settings(100.0, 0.01));
  EXPECT_FALSE(r2.x == x_first);
}

TEST(FaultyPlant, FixedLatencyHoldsThePreviousInputForPartOfTheSample) {
  PlantFaults faults;
  faults.latency = 0.04;
  ExactDoubleIntegrator inner;
  FaultyPlant plant(inner, faults);
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  // By hand: over each 0.1 s sample, the previous applied input for 0.04 s (zero before the
  // first), then the new one for 0.06 s.
  double p = 1.0, v = 0.0, previous = 0.0;
  const auto zoh = [&](double h, double u) {
    p += h * v + 0.5 * h * h * u;
    v += h * u;
  };
  for (int k = 0; k < r.steps(); ++k) {
    const double u = -2.0 * p - 3.0 * v;
    EXPECT_NEAR(r.u(0, k), u, 1e-12) << k;
    zoh(0.04, previous);
    zoh(0.06, u);
    previous = u;
    EXPECT_NEAR(r.x(0, k + 1), p, 1e-12) << k;
    EXPECT_NEAR(r.x(1, k + 1), v, 1e-12) << k;
  }
}

TEST(FaultyPlant, LatencyOfOneSampleDelaysTheInputByOneSample) {
  PlantFaults faults;
  faults.latency = 0.1;
  ExactDoubleIntegrator inner;
  FaultyPlant plant(inner, faults);
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  EXPECT_DOUBLE_EQ(r.x(1, 1), 0.0);  // nothing acted over the first sample
  for (int k = 1; k < r.steps(); ++k) {
    EXPECT_NEAR(r.x(1, k + 1), r.x(1, k) + 0.1 * r.u(0, k - 1), 1e-12) << k;
  }
}

/// A plant that reports a fixed compute time: the delay follows it.
TEST(FaultyPlant, ComputeTimeDelayEqualsTheSameFixedLatency) {
  PlantFaults by_time;
  by_time.delay = DelayMode::ComputeTime;
  ExactDoubleIntegrator inner_a;
  FaultyPlant a(inner_a, by_time);
  PlantFaults fixed;
  fixed.latency = 0.03;
  ExactDoubleIntegrator inner_b;
  FaultyPlant b(inner_b, fixed);
  Vector x0(2);
  x0 << 1.0, 0.5;
  Vector xa = x0, xb = x0;
  Vector u(1);
  a.reset(0.0, x0);
  b.reset(0.0, x0);
  for (int k = 0; k < 5; ++k) {
    u[0] = -1.0 + 0.3 * k;
    a.noteComputeTime(0.03);
    a.step(0.1 * k, 0.1, xa, u);
    b.step(0.1 * k, 0.1, xb, u);
    EXPECT_TRUE(xa == xb) << k;
  }
  // Compute time longer than the sample: a whole-sample delay.
  a.noteComputeTime(0.5);
  const Vector before = xa;
  u[0] = 100.0;
  a.step(0.5, 0.1, xa, u);
  EXPECT_NEAR(xa[1], before[1] + 0.1 * 0.2, 1e-12);  // the previous input (-1 + 0.3 * 4)
}

TEST(FaultyPlant, ControlLoopWithEveryFaultDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  PlantFaults faults;
  faults.actuators.push_back(fault(ActuatorFault::Kind::Stuck, 2.0));
  ActuatorFault limit = fault(ActuatorFault::Kind::Limit, 1.0);
  limit.scale = 0.5;
  faults.actuators.push_back(limit);
  faults.noise_std = Vector::Constant(2, 0.01);
  faults.bias = Vector::Constant(2, 0.01);
  faults.latency = 0.003;
  ExactDoubleIntegrator inner;
  FaultyPlant plant(inner, faults, limits(-3.0), limits(3.0));
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, settings(5.0, 0.01));
  struct Count final : RunObserver {
    void onStart(const std::string&, int) override { counter.reset(); }
    void onFinish(const RunRecord&) override { allocations = counter.allocations(); }
    octane::testing::AllocationCounter counter;
    long allocations = -1;
  } loop;
  runner.run(&loop);
  EXPECT_EQ(loop.allocations, 0);
}

TEST(FaultyPlant, InvalidFaultsNameTheField) {
  const auto expectError = [](PlantFaults f, const std::string& needle) {
    ExactDoubleIntegrator inner;
    try {
      FaultyPlant plant(inner, f, limits(-1.0), limits(1.0));
      ADD_FAILURE() << "expected an error naming " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  PlantFaults f;
  f.actuators.push_back(fault(ActuatorFault::Kind::Lost, 0.0));
  f.actuators[0].input = 1;
  expectError(f, "actuators[0].input: expected an input index in 0..0, got 1");
  f.actuators[0].input = 0;
  f.actuators[0].time = -1.0;
  expectError(f, "actuators[0].time");
  f.actuators[0].time = 0.0;
  f.actuators[0].kind = ActuatorFault::Kind::Limit;
  f.actuators[0].lower = 2.0;
  f.actuators[0].upper = 1.0;
  expectError(f, "actuators[0].upper: expected upper >= lower = 2, got 1");
  PlantFaults g;
  g.noise_std = Vector::Constant(2, -0.1);
  expectError(g, "noise_std[0]: expected a number >= 0, got -0.1");
  g.noise_std = Vector::Constant(3, 0.1);
  expectError(g, "noise_std");
  PlantFaults h;
  h.bias = Vector::Constant(2, std::numeric_limits<double>::quiet_NaN());
  expectError(h, "bias[0]: expected a finite number");
  PlantFaults l;
  l.latency = -0.001;
  expectError(l, "latency: expected a finite time >= 0 s, got -0.001");
}

}  // namespace
}  // namespace octane::experiments
