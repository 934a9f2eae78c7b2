#include "octane/experiments/harness/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/run_metrics.hpp"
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

TEST(ClosedLoopRunner, RecordsEverySampleAndStepsThePlantWithTheHeldInput) {
  ExactDoubleIntegrator plant;
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  ASSERT_EQ(r.steps(), 10);
  EXPECT_EQ(r.t.size(), 11);
  EXPECT_DOUBLE_EQ(r.t[10], 1.0);
  EXPECT_EQ(r.state_names[1], "velocity");
  EXPECT_EQ(r.input_names[0], "force");
  EXPECT_EQ(r.controller, "test feedback");
  // Replays the loop by hand: u_k = -2 p - 3 v, then the exact ZOH step.
  double p = 1.0, v = 0.0;
  for (int k = 0; k < 10; ++k) {
    const double u = -2.0 * p - 3.0 * v;
    EXPECT_DOUBLE_EQ(r.u(0, k), u) << k;
    EXPECT_DOUBLE_EQ(r.x(0, k), p) << k;
    p += 0.1 * v + 0.005 * u;
    v += 0.1 * u;
  }
  EXPECT_DOUBLE_EQ(r.x(0, 10), p);
  EXPECT_DOUBLE_EQ(r.x(1, 10), v);
  EXPECT_EQ(plant.resets, 1);
}

/// Counts the allocations between onStart (after plant and controller resets) and onFinish:
/// exactly the control loop.
class LoopAllocations final : public RunObserver {
 public:
  void onStart(const std::string&, int) override { counter_.reset(); }
  void onStep(int, int) override { ++steps; }
  void onFinish(const RunRecord&) override { allocations = counter_.allocations(); }
  long allocations = -1;
  int steps = 0;

 private:
  octane::testing::AllocationCounter counter_;
};

TEST(ClosedLoopRunner, ControlLoopDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  ExactDoubleIntegrator plant;
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, settings(10.0, 0.01));
  LoopAllocations loop;
  runner.run(&loop);
  EXPECT_EQ(loop.steps, 1000);
  EXPECT_EQ(loop.allocations, 0);
  // A second run reuses the same storage.
  runner.run(&loop);
  EXPECT_EQ(loop.allocations, 0);
  // The counter does see allocations (the test can fail).
  octane::testing::AllocationCounter count;
  { std::vector<double> v(100); }
  EXPECT_GT(count.allocations(), 0);
}

TEST(ClosedLoopRunner, FailureStatusesAreRecordedAndTheRunContinues) {
  ExactDoubleIntegrator plant;
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  int failures = 0;
  for (const auto& s : r.stats) failures += s.status != SolveStatus::Success;
  EXPECT_EQ(failures, 3);  // steps 2, 5, 8
  EXPECT_EQ(r.stats[2].status, SolveStatus::MaxIterations);
  EXPECT_EQ(r.stats[3].iterations, 3);
  EXPECT_TRUE(r.x.allFinite());
}

// A controller that throws ends its own run at that sample, with the controller, the time and the
// message; the record keeps what was reached, and the runner can run again.
TEST(ClosedLoopRunner, AControllerThatThrowsEndsItsRunNamingControllerAndTime) {
  ExactDoubleIntegrator plant;
  TestFeedback controller(2.0, 3.0, 4);
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, settings());
  const RunRecord& r = runner.run();
  EXPECT_EQ(r.end, RunEnd::ControllerFailed);
  EXPECT_STREQ(toString(r.end), "controller_failed");
  EXPECT_EQ(r.steps(), 4);   // steps 0..3 were applied
  EXPECT_EQ(r.t.size(), 5);  // samples 0..4: sample 4 is the one the controller failed at
  EXPECT_DOUBLE_EQ(r.x(0, 0), 1.0);
  for (const char* needle :
       {"controller 'test feedback'", "t=0.4 s", "step 5 of 10", "test controller failure"}) {
    EXPECT_NE(r.end_message.find(needle), std::string::npos) << needle << " in " << r.end_message;
  }
  const RunMetrics m = computeMetrics(r);
  EXPECT_TRUE(m.controller_failed);
  EXPECT_FALSE(m.plant_failed);
  // An observer's exception (an interrupt) is not the controller's: it propagates.
  struct Interrupt final : RunObserver {
    void onStep(int k, int) override {
      if (k == 2) throw Error("interrupted");
    }
  } interrupt;
  TestFeedback fine;
  ClosedLoopRunner again(plant, fine, reference, settings());
  EXPECT_THROW(again.run(&interrupt), Error);
}

/// The exact double integrator with injected failures: its measurement is NaN at step
/// `nan_measure_at`, its state turns NaN in step `nan_state_at`.
class BrokenPlant final : public Plant {
 public:
  BrokenPlant(int nan_measure_at, int nan_state_at)
      : Plant("broken plant", 2, 1), nan_measure_at_(nan_measure_at), nan_state_at_(nan_state_at) {}

 protected:
  void doReset(double, const VectorCRef&) override { steps_ = 0; }
  void doStep(double, double dt, VectorRef x, const VectorCRef& u) override {
    x[0] += dt * x[1] + 0.5 * dt * dt * u[0];
    x[1] += dt * u[0];
    if (steps_++ == nan_state_at_) x[1] = std::numeric_limits<double>::quiet_NaN();
  }
  void doMeasure(double, const VectorCRef& x, VectorRef measured) override {
    measured = x;
    if (steps_ == nan_measure_at_) measured[0] = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  int nan_measure_at_;
  int nan_state_at_;
  int steps_ = 0;
};

/// u_ref NaN-free, x_ref[0] NaN on [t_bad, t_bad + 0.1).
class GlitchingReference final : public ReferenceTrajectory {
 public:
  explicit GlitchingReference(double t_bad) : t_bad_(t_bad) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void evaluate(double t, VectorRef x_ref, VectorRef u_ref) const override {
    x_ref.setZero();
    u_ref.setZero();
    if (t >= t_bad_ - 1e-9 && t < t_bad_ + 0.1 - 1e-9)
      x_ref[0] = std::numeric_limits<double>::quiet_NaN();
  }

 private:
  double t_bad_;
};

TEST(ClosedLoopRunner, NonFiniteMeasurementGetsTheFallbackAndTheRunContinues) {
  BrokenPlant plant(4, -1);
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  EXPECT_EQ(r.end, RunEnd::Completed);
  EXPECT_EQ(r.steps(), 10);
  EXPECT_EQ(r.stats[4].status, SolveStatus::Fallback);
  EXPECT_EQ(r.stats[4].non_finite, NonFinite::State);
  EXPECT_EQ(r.u(0, 4), r.u(0, 3));  // the last finite input held
  EXPECT_TRUE(r.x.allFinite());
  EXPECT_TRUE(r.u.allFinite());
  const RunMetrics m = computeMetrics(r);
  EXPECT_EQ(m.non_finite_state, 1);
  EXPECT_EQ(m.non_finite_reference + m.non_finite_output, 0);
}

TEST(ClosedLoopRunner, NonFiniteReferenceGetsTheFallback) {
  ExactDoubleIntegrator plant;
  TestFeedback controller;
  GlitchingReference reference(0.3);
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  EXPECT_EQ(r.stats[3].non_finite, NonFinite::Reference);
  EXPECT_EQ(r.stats[3].status, SolveStatus::Fallback);
  EXPECT_EQ(r.u(0, 3), r.u(0, 2));
  EXPECT_EQ(r.stats[4].non_finite, NonFinite::None);
  EXPECT_TRUE(r.u.allFinite());
  EXPECT_EQ(computeMetrics(r).non_finite_reference, 1);
}

/// TestFeedback whose output is NaN on one call (a diverged solver).
class NanOnce final : public Controller {
 public:
  explicit NanOnce(int at) : Controller("nan once", 2, 1), at_(at) {}

 protected:
  void doReset(double, const VectorCRef&) override { calls_ = 0; }
  void doComputeInput(double, const VectorCRef& x, const ReferenceTrajectory&, VectorRef u,
                      ControllerStats&) override {
    u[0] = calls_++ == at_ ? std::numeric_limits<double>::quiet_NaN() : -2.0 * x[0] - 3.0 * x[1];
  }

 private:
  int at_;
  int calls_ = 0;
};

TEST(ClosedLoopRunner, NonFiniteControllerOutputNeverReachesThePlant) {
  ExactDoubleIntegrator plant;
  NanOnce controller(6);
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  const RunRecord r = runClosedLoop(plant, controller, reference, settings());
  EXPECT_EQ(r.stats[6].non_finite, NonFinite::Output);
  EXPECT_EQ(r.u(0, 6), r.u(0, 5));
  EXPECT_EQ(r.u_applied(0, 6), r.u(0, 5));
  EXPECT_TRUE(r.x.allFinite());
  const RunMetrics m = computeMetrics(r);
  EXPECT_EQ(m.non_finite_output, 1);
  EXPECT_EQ(m.failures, 1);
  bool named = false;
  for (const auto& v : m.named()) {
    if (v.key == "non_finite_steps") named = v.value == 1.0;
  }
  EXPECT_TRUE(named);
}

TEST(ClosedLoopRunner, NonFinitePlantStateEndsTheRunWithAClearStatus) {
  BrokenPlant plant(-1, 3);
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, settings());
  const RunRecord& r = runner.run();
  EXPECT_EQ(r.end, RunEnd::PlantFailed);
  EXPECT_EQ(r.steps(), 3);  // steps 0, 1, 2 reached valid states
  EXPECT_EQ(r.t.size(), 4);
  EXPECT_TRUE(r.x.allFinite());
  EXPECT_NE(r.end_message.find("controller 'test feedback'"), std::string::npos) << r.end_message;
  EXPECT_NE(r.end_message.find("t=0.3 s"), std::string::npos) << r.end_message;
  EXPECT_NE(r.end_message.find("entry 1 is nan"), std::string::npos) << r.end_message;
  const RunMetrics m = computeMetrics(r);
  EXPECT_TRUE(m.plant_failed);
  EXPECT_NEAR(m.completed_time, 0.3, 1e-12);
  // The next run is whole again (a plant that no longer fails).
  BrokenPlant good(-1, -1);
  ClosedLoopRunner again(good, controller, reference, settings());
  again.run();
  EXPECT_EQ(again.record().steps(), 10);
  EXPECT_EQ(runner.run().steps(), 3);  // and the same storage resizes
}

TEST(ClosedLoopRunner, FallbackStepsDoNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  BrokenPlant plant(40, -1);
  NanOnce controller(70);
  GlitchingReference reference(0.5);
  ClosedLoopRunner runner(plant, controller, reference, settings(1.0, 0.01));
  LoopAllocations loop;
  runner.run(&loop);
  EXPECT_EQ(loop.allocations, 0);
  const RunMetrics m = computeMetrics(runner.record());
  EXPECT_EQ(m.non_finite_state, 1);
  EXPECT_EQ(m.non_finite_output, 1);
  EXPECT_EQ(m.non_finite_reference, 10);
}

TEST(ClosedLoopRunner, ObserverSeesEveryStep) {
  struct Counting final : RunObserver {
    int started = 0, steps = 0, last = 0, finished = 0;
    void onStart(const std::string&, int) override { ++started; }
    void onStep(int k, int) override {
      ++steps;
      last = k;
    }
    void onFinish(const RunRecord&) override { ++finished; }
  } observer;
  ExactDoubleIntegrator plant;
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  runClosedLoop(plant, controller, reference, settings(), &observer);
  EXPECT_EQ(observer.started, 1);
  EXPECT_EQ(observer.steps, 10);
  EXPECT_EQ(observer.last, 10);
  EXPECT_EQ(observer.finished, 1);
}

TEST(ClosedLoopRunner, RejectsBadSettingsAndSizes) {
  ExactDoubleIntegrator plant;
  TestFeedback controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  auto expectError = [&](RunSettings s, const char* needle) {
    try {
      ClosedLoopRunner runner(plant, controller, reference, s);
      FAIL() << "expected octane::Error containing " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError({1.0, -0.01, Vector::Zero(2)}, "dt");
  expectError({0.0, 0.01, Vector::Zero(2)}, "duration");
  expectError({1.0, 0.3, Vector::Zero(2)}, "whole multiple of dt");
  expectError({1.0, 2.0, Vector::Zero(2)}, "dt <= duration");
  expectError({1.0, 0.1, Vector::Zero(3)}, "x0");
  expectError({1.0, 0.1, Vector::Constant(2, std::nan(""))}, "x0");
  ConstantReference wrong(Vector::Zero(3), Vector::Zero(1));
  EXPECT_THROW(ClosedLoopRunner(plant, controller, wrong, settings()), Error);
}

}  // namespace
}  // namespace octane::experiments
