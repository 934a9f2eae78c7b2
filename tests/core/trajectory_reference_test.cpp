// Time-varying references (core/trajectory_reference.hpp): the interpolants' exactness and
// boundary conditions, holding outside the knots, steps and sinusoids with their derivatives,
// derived velocities, the inverse-dynamics feed-forward on two models, and evaluate() without
// allocation.
#include "octane/core/trajectory_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "octane/core/error.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane {
namespace {

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

/// Two entries at knots 0, 1, 3: entry 0 = (0, 2, -1), entry 1 = (1, 1, 4).
KnotInterpolant knots(Interpolation method, Matrix slopes = Matrix()) {
  Matrix v(2, 3);
  v << 0.0, 2.0, -1.0, 1.0, 1.0, 4.0;
  return KnotInterpolant(vec({0.0, 1.0, 3.0}), v, method, std::move(slopes));
}

struct Sample {
  Vector v, d1, d2;
};
Sample at(const TimeSignal& s, double t) {
  Sample out{Vector(s.size()), Vector(s.size()), Vector(s.size())};
  s.evaluate(t, out.v, out.d1, out.d2);
  return out;
}

TEST(KnotInterpolant, LinearIsExactAtKnotsAndMidpoints) {
  const auto f = knots(Interpolation::Linear);
  EXPECT_TRUE(at(f, 0.0).v.isApprox(vec({0.0, 1.0})));
  EXPECT_TRUE(at(f, 1.0).v.isApprox(vec({2.0, 1.0})));
  EXPECT_TRUE(at(f, 3.0).v.isApprox(vec({-1.0, 4.0})));
  EXPECT_TRUE(at(f, 0.5).v.isApprox(vec({1.0, 1.0})));
  EXPECT_TRUE(at(f, 2.0).v.isApprox(vec({0.5, 2.5})));
  EXPECT_TRUE(at(f, 2.0).d1.isApprox(vec({-1.5, 1.5})));
  EXPECT_EQ(at(f, 2.0).d2.norm(), 0.0);
  // At an interior knot the segment starting there gives the slope.
  EXPECT_TRUE(at(f, 1.0).d1.isApprox(vec({-1.5, 1.5})));
}

TEST(KnotInterpolant, HoldsTheFirstBeforeAndTheLastAfter) {
  for (auto method : {Interpolation::Linear, Interpolation::CubicHermite,
                      Interpolation::MinimumJerk, Interpolation::ZeroOrderHold}) {
    const auto f = knots(method);
    const Sample before = at(f, -5.0);
    const Sample after = at(f, 100.0);
    EXPECT_EQ(before.v, vec({0.0, 1.0})) << toString(method);
    EXPECT_EQ(after.v, vec({-1.0, 4.0})) << toString(method);
    EXPECT_EQ(before.d1.norm() + before.d2.norm() + after.d1.norm() + after.d2.norm(), 0.0);
  }
  // One knot: a constant.
  const KnotInterpolant one(vec({2.0}), Matrix::Constant(1, 1, 7.0), Interpolation::MinimumJerk);
  EXPECT_EQ(at(one, 0.0).v[0], 7.0);
  EXPECT_EQ(at(one, 9.0).v[0], 7.0);
}

TEST(KnotInterpolant, CubicHermiteReproducesACubicFromItsSlopes) {
  const auto p = [](double t) { return 1.0 - 2.0 * t + 0.5 * t * t + 0.25 * t * t * t; };
  const auto dp = [](double t) { return -2.0 + t + 0.75 * t * t; };
  const auto ddp = [](double t) { return 1.0 + 1.5 * t; };
  const Vector t = vec({-1.0, 0.5, 2.0, 2.5});
  Matrix v(1, 4), s(1, 4);
  for (int k = 0; k < 4; ++k) {
    v(0, k) = p(t[k]);
    s(0, k) = dp(t[k]);
  }
  const KnotInterpolant f(t, v, Interpolation::CubicHermite, s);
  for (double x = -1.0 + 1.0 / 64; x < 2.5; x += 0.0625) {  // inside (the ends are held)
    const Sample a = at(f, x);
    EXPECT_NEAR(a.v[0], p(x), 1e-12) << x;
    EXPECT_NEAR(a.d1[0], dp(x), 1e-12) << x;
    EXPECT_NEAR(a.d2[0], ddp(x), 1e-11) << x;
  }
}

TEST(KnotInterpolant, CubicHermiteDefaultSlopesAreCatmullRomWithRestingEnds) {
  const auto f = knots(Interpolation::CubicHermite);
  EXPECT_EQ(f.slopes().col(0).norm(), 0.0);
  EXPECT_EQ(f.slopes().col(2).norm(), 0.0);
  EXPECT_TRUE(f.slopes().col(1).isApprox(vec({(-1.0 - 0.0) / 3.0, (4.0 - 1.0) / 3.0})));
  EXPECT_TRUE(at(f, 1.0).v.isApprox(vec({2.0, 1.0})));
  EXPECT_TRUE(at(f, 1.0).d1.isApprox(f.slopes().col(1)));
  EXPECT_NEAR(at(f, 3.0 - 1e-9).d1.norm(), 0.0, 1e-7);  // joins the held end smoothly
}

TEST(KnotInterpolant, MinimumJerkRestsAtEveryKnotAndIsSymmetric) {
  const auto f = knots(Interpolation::MinimumJerk);
  for (double t : {0.0, 1.0, 3.0}) {
    for (double eps : {1e-9, -1e-9}) {
      const Sample a = at(f, t + eps);
      EXPECT_NEAR(a.d1.norm(), 0.0, 1e-12) << t + eps;
      EXPECT_NEAR(a.d2.norm(), 0.0, 1e-6) << t + eps;
    }
  }
  EXPECT_TRUE(at(f, 1.0).v.isApprox(vec({2.0, 1.0})));
  // Point symmetric about the segment's midpoint, where it passes through the mean.
  EXPECT_TRUE(at(f, 2.0).v.isApprox(vec({0.5, 2.5})));
  for (double s = 0.05; s < 1.0; s += 0.1) {
    const Vector sum = at(f, 1.0 + 2.0 * s).v + at(f, 3.0 - 2.0 * s).v;
    EXPECT_TRUE(sum.isApprox(vec({1.0, 5.0}), 1e-12)) << s;
  }
  // The derivatives are those of the values (central differences).
  for (double t : {0.3, 1.7, 2.4}) {
    const double h = 1e-6;
    const Vector fd1 = (at(f, t + h).v - at(f, t - h).v) / (2 * h);
    const Vector fd2 = (at(f, t + h).d1 - at(f, t - h).d1) / (2 * h);
    EXPECT_TRUE(at(f, t).d1.isApprox(fd1, 1e-6)) << t;
    EXPECT_TRUE(at(f, t).d2.isApprox(fd2, 1e-6)) << t;
  }
  // Peak velocity 15/8 of the mean velocity, at the midpoint.
  EXPECT_NEAR(at(f, 0.5).d1[0], 1.875 * 2.0, 1e-12);
}

TEST(KnotInterpolant, ZeroOrderHoldKeepsEachValueOverItsInterval) {
  const auto f = knots(Interpolation::ZeroOrderHold);
  EXPECT_EQ(at(f, 0.999).v, vec({0.0, 1.0}));
  EXPECT_EQ(at(f, 1.0).v, vec({2.0, 1.0}));
  EXPECT_EQ(at(f, 2.999).v, vec({2.0, 1.0}));
  // A sample time computed as k dt that lands a rounding error before a knot takes the knot's
  // value (a plan's inputs must not slip by one interval).
  EXPECT_EQ(at(f, 1.0 - 1e-14).v, vec({2.0, 1.0}));
  EXPECT_EQ(at(f, 3.0 - 1e-14).v, vec({-1.0, 4.0}));
}

TEST(KnotInterpolant, RefusesBadKnots) {
  EXPECT_THROW(KnotInterpolant(Vector(0), Matrix(1, 0), Interpolation::Linear), Error);
  EXPECT_THROW(KnotInterpolant(vec({0.0, 0.0}), Matrix::Zero(1, 2), Interpolation::Linear), Error);
  EXPECT_THROW(KnotInterpolant(vec({0.0, 1.0}), Matrix::Zero(1, 3), Interpolation::Linear), Error);
  Matrix nan = Matrix::Zero(1, 2);
  nan(0, 1) = std::nan("");
  EXPECT_THROW(KnotInterpolant(vec({0.0, 1.0}), nan, Interpolation::Linear), Error);
  EXPECT_THROW(KnotInterpolant(vec({0.0, 1.0}), Matrix::Zero(1, 2), Interpolation::Linear,
                               Matrix::Zero(1, 2)),
               Error);
}

TEST(StepAndSinusoid, ValuesAndDerivatives) {
  const StepSignal step(vec({0.0, 1.0}), vec({2.0, -1.0}), vec({1.0, 2.0}));
  EXPECT_EQ(at(step, 0.5).v, vec({0.0, 1.0}));
  EXPECT_EQ(at(step, 1.0).v, vec({2.0, 1.0}));
  EXPECT_EQ(at(step, 2.5).v, vec({2.0, -1.0}));
  EXPECT_EQ(at(step, 2.5).d1.norm(), 0.0);

  const SinusoidSignal sine(vec({1.0, 0.0}), vec({0.5, 2.0}), vec({0.25, 1.0}),
                            vec({0.0, std::numbers::pi / 2}));
  const double t = 0.7;
  const double w0 = 2 * std::numbers::pi * 0.25;
  const double w1 = 2 * std::numbers::pi;
  const Sample a = at(sine, t);
  EXPECT_NEAR(a.v[0], 1.0 + 0.5 * std::sin(w0 * t), 1e-15);
  EXPECT_NEAR(a.v[1], 2.0 * std::cos(w1 * t), 1e-14);
  EXPECT_NEAR(a.d1[0], 0.5 * w0 * std::cos(w0 * t), 1e-14);
  EXPECT_NEAR(a.d2[1], -2.0 * w1 * w1 * std::cos(w1 * t), 1e-12);
  EXPECT_THROW(SinusoidSignal(vec({0.0}), vec({1.0}), vec({-1.0}), vec({0.0})), Error);
}

TEST(SignalReference, DerivedVelocitiesAreThePositionsDerivative) {
  Matrix q(2, 3);
  q << 0.0, 1.0, 0.5, 0.0, -1.0, 2.0;
  auto f = std::make_shared<KnotInterpolant>(vec({0.0, 1.0, 2.0}), q, Interpolation::MinimumJerk);
  // The cart-pole's state (positions, velocities): 2 positions.
  const SignalReference r(f, Velocities::Derived, 4, 1);
  Vector x(4), xdot(4), u(1);
  r.evaluate(0.4, x, u);
  const Sample s = at(*f, 0.4);
  EXPECT_EQ(x.head(2), s.v);
  EXPECT_EQ(x.tail(2), s.d1);
  EXPECT_EQ(u[0], 0.0);
  r.evaluateState(0.4, x, xdot);
  EXPECT_EQ(xdot.head(2), s.d1);
  EXPECT_EQ(xdot.tail(2), s.d2);
  EXPECT_THROW(SignalReference(f, Velocities::Derived, 3, 1), Error);
  EXPECT_THROW(SignalReference(f, Velocities::Given, 4, 1), Error);
}

TEST(SignalReference, EvaluateDoesNotAllocate) {
  ASSERT_TRUE(testing::allocationCountingWorks());
  Matrix q(1, 3);
  q << 0.0, 1.0, 0.5;
  const Vector t = vec({0.0, 1.0, 2.0});
  std::vector<std::shared_ptr<const TimeSignal>> signals;
  for (auto m : {Interpolation::Linear, Interpolation::CubicHermite, Interpolation::MinimumJerk,
                 Interpolation::ZeroOrderHold}) {
    signals.push_back(std::make_shared<KnotInterpolant>(t, q, m));
  }
  signals.push_back(std::make_shared<StepSignal>(vec({0.0}), vec({1.0}), vec({0.5})));
  signals.push_back(
      std::make_shared<SinusoidSignal>(vec({0.0}), vec({1.0}), vec({1.0}), vec({0.0})));
  auto u = std::make_shared<KnotInterpolant>(t, q, Interpolation::Linear);
  std::vector<std::unique_ptr<SignalReference>> refs;
  for (const auto& s : signals) {
    refs.push_back(std::make_unique<SignalReference>(s, Velocities::Derived, 2, 1, u));
    refs.push_back(std::make_unique<SignalReference>(s, Velocities::Given, 1, 1));
  }
  Vector x(2), xdot(2), uu(1);
  testing::AllocationCounter count;
  for (const auto& r : refs) {
    for (double tt = -0.5; tt < 3.0; tt += 0.01) {
      r->evaluate(tt, x.head(r->nx()), uu);
      r->evaluateState(tt, x.head(r->nx()), xdot.head(r->nx()));
    }
  }
  EXPECT_EQ(count.allocations(), 0);
}

TEST(InverseDynamics, DoubleIntegratorInputIsMassTimesAcceleration) {
  const models::DoubleIntegrator model(2.0);
  Matrix q(1, 3);
  q << 0.0, 1.0, -0.5;
  auto f = std::make_shared<KnotInterpolant>(vec({0.0, 1.0, 2.5}), q, Interpolation::MinimumJerk);
  const SignalReference r(f, Velocities::Derived, 2, 1);
  const Vector grid = uniformGrid(0.0, 2.5, 0.01);
  const auto u = inverseDynamicsInputs(model, r, grid);
  for (Eigen::Index i = 0; i < grid.size(); ++i) {
    EXPECT_NEAR(u->values()(0, i), 2.0 * at(*f, grid[i]).d2[0], 1e-9) << grid[i];
  }
}

TEST(InverseDynamics, CartPoleAtRestNeedsNoForceAndALeastSquaresForceWhenMoving) {
  const models::CartPole model;
  // Cart position and pole angle; the pole stays upright while the cart accelerates, which the
  // model cannot do exactly: the input minimises the residual of both accelerations.
  Matrix q(2, 2);
  q << 0.0, 1.0, 0.0, 0.0;
  auto f = std::make_shared<KnotInterpolant>(vec({0.0, 2.0}), q, Interpolation::MinimumJerk);
  const SignalReference r(f, Velocities::Derived, 4, 1);
  const Vector grid = uniformGrid(0.0, 2.0, 0.05);
  const auto u = inverseDynamicsInputs(model, r, grid);
  EXPECT_NEAR(u->values()(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(u->values()(0, grid.size() - 1), 0.0, 1e-12);
  // At t = 0.5 the cart accelerates forward: the least-squares force is the one minimising
  // |f(x, u) - xdot|, so no other force does better.
  Vector x(4), xdot(4), uu(1);
  r.evaluateState(0.5, x, xdot);
  u->evaluate(0.5, uu);
  auto ws = model.makeWorkspace();
  const auto residual = [&](double force) {
    model.calc(x, Vector::Constant(1, force), *ws);
    return (ws->f - xdot).norm();
  };
  EXPECT_GT(uu[0], 0.0);
  EXPECT_LE(residual(uu[0]), residual(uu[0] + 1e-3) + 1e-12);
  EXPECT_LE(residual(uu[0]), residual(uu[0] - 1e-3) + 1e-12);
}

}  // namespace
}  // namespace octane
