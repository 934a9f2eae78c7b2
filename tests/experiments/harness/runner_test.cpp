#include "octane/experiments/runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "octane/core/error.hpp"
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

TEST(ClosedLoopRunner, ControllerExceptionsPropagate) {
  ExactDoubleIntegrator plant;
  TestFeedback controller(2.0, 3.0, 4);
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, settings());
  EXPECT_THROW(runner.run(), std::runtime_error);
  EXPECT_DOUBLE_EQ(runner.record().x(0, 0), 1.0);  // samples up to the failure are kept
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
