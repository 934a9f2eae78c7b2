// Automatic derivatives for user terms (octane/core/autodiff.hpp): exact values against
// hand-computed derivatives, no allocation in calc/calcDiff, and the bad-input checks of the
// interfaces they implement. (Every autodiff kind also runs through tests/conformance.)
#include "octane/core/autodiff.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "octane/core/finite_difference.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Matrix;
using octane::Vector;

// l = x0^2 x1 + sin(x1) u0 + u0^2 u1: gradient and Hessian by hand.
auto testCost() {
  return octane::makeAutoDiffCost<2, 2>("test", [](const auto& x, const auto& u) {
    using std::sin;
    return x[0] * x[0] * x[1] + sin(x[1]) * u[0] + u[0] * u[0] * u[1];
  });
}

TEST(AutoDiffCost, ValueGradientAndHessianAreExact) {
  auto cost = testCost();
  auto d = cost->makeWorkspace();
  const Vector x = (Vector(2) << 0.7, -1.3).finished();
  const Vector u = (Vector(2) << 0.4, 2.1).finished();
  const Vector zx = Vector::Zero(2), zu = Vector::Zero(2);
  cost->calcDiff(x, u, zx, zu, *d);
  const double x0 = x[0], x1 = x[1], u0 = u[0], u1 = u[1];
  EXPECT_NEAR(d->value, x0 * x0 * x1 + std::sin(x1) * u0 + u0 * u0 * u1, 1e-15);
  EXPECT_NEAR(d->lx[0], 2 * x0 * x1, 1e-15);
  EXPECT_NEAR(d->lx[1], x0 * x0 + std::cos(x1) * u0, 1e-15);
  EXPECT_NEAR(d->lu[0], std::sin(x1) + 2 * u0 * u1, 1e-15);
  EXPECT_NEAR(d->lu[1], u0 * u0, 1e-15);
  Matrix lxx(2, 2), luu(2, 2), lux(2, 2);
  lxx << 2 * x1, 2 * x0, 2 * x0, -std::sin(x1) * u0;
  luu << 2 * u1, 2 * u0, 2 * u0, 0.0;
  lux << 0.0, std::cos(x1), 0.0, 0.0;
  EXPECT_LT((d->lxx - lxx).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((d->luu - luu).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((d->lux - lux).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(cost->exactHessian());
  // calcGradient (first order only) agrees with calcDiff.
  auto g = cost->makeWorkspace();
  cost->calcGradient(x, u, zx, zu, *g);
  EXPECT_EQ(g->value, d->value);
  EXPECT_EQ(g->lx, d->lx);
  EXPECT_EQ(g->lu, d->lu);
  cost->calc(x, u, zx, zu, *g);
  EXPECT_EQ(g->value, d->value);
}

TEST(AutoDiff, EvaluationsDoNotAllocate) {
  auto cost = testCost();
  auto cd = cost->makeWorkspace();
  auto model = octane::makeAutoDiffDynamics<2, 1, 1>(
      "pendulum",
      [](const auto& x, const auto& u, const auto& p, auto& xdot) {
        using std::sin;
        xdot[0] = x[1];
        xdot[1] = -p[0] * sin(x[0]) + u[0];
      },
      {"angle", "rate"}, {"torque"}, Vector::Constant(1, 9.81));
  auto md = model->makeWorkspace();
  auto con = octane::makeAutoDiffConstraint<2, 1, 1>(
      "c", [](const auto& x, const auto& u, auto& g) { g[0] = x[0] * u[0] + x[1]; },
      Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
  auto gd = con->makeWorkspace();
  const Vector x = Vector::Constant(2, 0.3), u2 = Vector::Constant(2, 0.2),
               u1 = Vector::Constant(1, 0.2);
  const Vector z2 = Vector::Zero(2);
  octane::testing::AllocationCounter count;
  cost->calc(x, u2, z2, z2, *cd);
  cost->calcDiff(x, u2, z2, z2, *cd);
  cost->calcGradient(x, u2, z2, z2, *cd);
  model->calc(x, u1, *md);
  model->calcDiff(x, u1, *md);
  con->calc(x, u1, *gd);
  con->calcDiff(x, u1, *gd);
  EXPECT_EQ(count.allocations(), 0);
  // The model's parameter Jacobian: d(xdot_1)/dg = -sin(angle).
  EXPECT_NEAR(md->fp(1, 0), -std::sin(0.3), 1e-15);
  EXPECT_EQ(model->stateNames()[1], "rate");
  EXPECT_TRUE(octane::checkDerivatives(*model, x, u1, model->defaultParameters()).passed);
}

TEST(AutoDiff, ChecksArgumentsLikeAnyTerm) {
  auto cost = testCost();
  auto d = cost->makeWorkspace();
  const Vector z2 = Vector::Zero(2);
  EXPECT_THROW(cost->calcDiff(Vector::Zero(3), z2, Vector::Zero(3), z2, *d), octane::Error);
  const std::string size = octane::testing::messageOf([] {
    octane::makeAutoDiffConstraint<1, 1, 2>(
        "two rows",
        [](const auto& x, const auto& u, auto& g) {
          g[0] = x[0];
          g[1] = u[0];
        },
        Vector::Zero(1), Vector::Zero(2));
  });
  EXPECT_NE(size.find("AutoDiffConstraint: lower"), std::string::npos) << size;
  auto terminal =
      octane::makeAutoDiffCost<3, 0>("phi", [](const auto& w, const auto&) { return w[2]; });
  EXPECT_FALSE(terminal->dependsOnInput());
}

}  // namespace
