// The controller boundary (Controller::computeInput): nothing non-finite passes it. Shown on a
// double-integrator feedback, with each non-finite input injected in turn.
#include "octane/core/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "octane/core/error.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// u = u_ref - 2 (p - p_ref) - 3 (v - v_ref) on (position, velocity); returns NaN on the calls
/// listed in nan_on (its "solver" diverged).
class Feedback final : public Controller {
 public:
  Feedback() : Controller("feedback", 2, 1), x_ref_(2), u_ref_(1) {}
  int calls = 0;
  int nan_on = -1;

 protected:
  void doReset(double, const VectorCRef&) override { calls = 0; }
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override {
    reference.evaluate(t, x_ref_, u_ref_);
    u[0] = u_ref_[0] - 2.0 * (x[0] - x_ref_[0]) - 3.0 * (x[1] - x_ref_[1]);
    if (calls++ == nan_on) u[0] = kNaN;
    stats.iterations = 7;
  }

 private:
  Vector x_ref_, u_ref_;
};

/// x_ref = 0, u_ref = 0.5; from t >= bad_from on, the entry `bad` of (x_ref, u_ref) is NaN.
class Reference final : public ReferenceTrajectory {
 public:
  explicit Reference(double bad_from = 1e9, int bad = 0) : bad_from_(bad_from), bad_(bad) {}
  int nx() const override { return 2; }
  int nu() const override { return 1; }
  void evaluate(double t, VectorRef x_ref, VectorRef u_ref) const override {
    x_ref.setZero();
    u_ref[0] = 0.5;
    if (t >= bad_from_) (bad_ < 2 ? x_ref[bad_] : u_ref[0]) = kNaN;
  }

 private:
  double bad_from_;
  int bad_;
};

Vector state(double p, double v) {
  Vector x(2);
  x << p, v;
  return x;
}

TEST(ControllerBoundary, FiniteStepsPassThroughUnchanged) {
  Feedback c;
  Reference r;
  c.reset(0.0, state(0, 0));
  Vector u(1);
  ControllerStats s;
  c.computeInput(0.0, state(1.0, 0.5), r, u, s);
  EXPECT_DOUBLE_EQ(u[0], 0.5 - 2.0 - 1.5);
  EXPECT_EQ(s.status, SolveStatus::Success);
  EXPECT_EQ(s.non_finite, NonFinite::None);
  EXPECT_EQ(s.iterations, 7);
}

TEST(ControllerBoundary, NonFiniteStateHoldsTheLastInputWithoutCallingTheController) {
  Feedback c;
  Reference r;
  c.reset(0.0, state(0, 0));
  Vector u(1);
  ControllerStats s;
  c.computeInput(0.0, state(1.0, 0.0), r, u, s);
  const double last = u[0];
  c.computeInput(0.01, state(kNaN, 0.0), r, u, s);
  EXPECT_EQ(c.calls, 1);  // the controller never saw the NaN
  EXPECT_EQ(s.status, SolveStatus::Fallback);
  EXPECT_EQ(s.non_finite, NonFinite::State);
  EXPECT_EQ(u[0], last);
  c.computeInput(0.02, state(0.0, std::numeric_limits<double>::infinity()), r, u, s);
  EXPECT_EQ(s.non_finite, NonFinite::State);
  EXPECT_EQ(u[0], last);
}

TEST(ControllerBoundary, WithoutAFiniteInputYetTheFallbackIsTheReferenceInputElseZero) {
  Feedback c;
  Reference r;
  Vector u(1);
  ControllerStats s;
  c.reset(0.0, state(0, 0));
  c.computeInput(0.0, state(kNaN, 0.0), r, u, s);
  EXPECT_EQ(u[0], 0.5);  // u_ref
  Reference bad_u_ref(0.0, 2);
  c.reset(0.0, state(0, 0));
  c.computeInput(0.0, state(0.0, 0.0), bad_u_ref, u, s);
  EXPECT_EQ(s.non_finite, NonFinite::Reference);
  EXPECT_EQ(u[0], 0.0);  // neither a last input nor a finite u_ref
  // reset() forgets the last input.
  c.computeInput(0.0, state(1.0, 0.0), r, u, s);
  c.reset(0.0, state(0, 0));
  c.computeInput(0.0, state(kNaN, 0.0), r, u, s);
  EXPECT_EQ(u[0], 0.5);
}

TEST(ControllerBoundary, NonFiniteReferenceIsNotPassedToTheController) {
  Feedback c;
  Reference r(0.05, 1);  // x_ref[1] NaN from t = 0.05 on
  c.reset(0.0, state(0, 0));
  Vector u(1);
  ControllerStats s;
  c.computeInput(0.0, state(1.0, 0.0), r, u, s);
  const double last = u[0];
  c.computeInput(0.05, state(2.0, 0.0), r, u, s);
  EXPECT_EQ(c.calls, 1);
  EXPECT_EQ(s.status, SolveStatus::Fallback);
  EXPECT_EQ(s.non_finite, NonFinite::Reference);
  EXPECT_EQ(u[0], last);
}

TEST(ControllerBoundary, NonFiniteControllerOutputIsReplacedAndCounted) {
  Feedback c;
  c.nan_on = 1;
  Reference r;
  c.reset(0.0, state(0, 0));
  Vector u(1);
  ControllerStats s;
  c.computeInput(0.0, state(1.0, 0.0), r, u, s);
  const double last = u[0];
  c.computeInput(0.01, state(0.9, 0.0), r, u, s);
  EXPECT_EQ(s.status, SolveStatus::Fallback);
  EXPECT_EQ(s.non_finite, NonFinite::Output);
  EXPECT_EQ(s.iterations, 7);  // the controller's own statistics are kept
  EXPECT_EQ(u[0], last);
  // The next finite step is the controller's again.
  c.computeInput(0.02, state(0.8, 0.0), r, u, s);
  EXPECT_EQ(s.status, SolveStatus::Success);
  EXPECT_DOUBLE_EQ(u[0], 0.5 - 1.6);
}

TEST(ControllerBoundary, FallbackDoesNotAllocate) {
  ASSERT_TRUE(testing::allocationCountingWorks());
  Feedback c;
  c.nan_on = 2;
  Reference r(0.03, 0);
  c.reset(0.0, state(0, 0));
  Vector u(1);
  Vector x = state(1.0, 0.0);
  Vector bad = state(kNaN, 0.0);
  ControllerStats s;
  testing::AllocationCounter count;
  for (int k = 0; k < 5; ++k) c.computeInput(0.01 * k, k == 1 ? bad : x, r, u, s);
  EXPECT_EQ(count.allocations(), 0);
  EXPECT_EQ(s.non_finite, NonFinite::Reference);
}

TEST(ControllerBoundary, WrongSizesStillThrow) {
  Feedback c;
  Reference r;
  Vector u(2);
  ControllerStats s;
  EXPECT_THROW(c.computeInput(0.0, state(0, 0), r, u, s), Error);
}

TEST(ControllerBoundary, NamesOfTheNonFiniteKinds) {
  EXPECT_EQ(toString(NonFinite::None), "none");
  EXPECT_EQ(toString(NonFinite::State), "state");
  EXPECT_EQ(toString(NonFinite::Reference), "reference");
  EXPECT_EQ(toString(NonFinite::Output), "output");
}

}  // namespace
}  // namespace octane
