#include "octane/core/cost.hpp"

#include <gtest/gtest.h>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace {

using octane::Matrix;
using octane::Vector;

TEST(QuadraticStateCost, ValueAndDerivatives) {
  Matrix Q(2, 2);
  Q << 2.0, 0.5, 0.5, 1.0;
  octane::QuadraticStateCost c("track", Q, 1);
  auto d = c.makeWorkspace();
  Vector x(2), xr(2), u(1), ur(1);
  x << 1.0, -2.0;
  xr << 0.5, 0.5;
  u << 3.0;
  ur << 0.0;
  c.calcDiff(x, u, xr, ur, *d);
  const Vector e = x - xr;
  EXPECT_NEAR(d->value, 0.5 * e.dot(Q * e), 1e-14);
  EXPECT_TRUE(d->lx.isApprox(Q * e));
  EXPECT_TRUE(d->lxx.isApprox(Q));
  EXPECT_TRUE(d->lu.isZero());
  EXPECT_FALSE(c.dependsOnInput());
}

TEST(QuadraticStateCost, RejectsIndefiniteOrNonSquareWeight) {
  Matrix Q(2, 2);
  Q << 1.0, 0.0, 0.0, -1.0;
  EXPECT_THROW(octane::QuadraticStateCost("bad", Q, 1), octane::Error);
  try {
    octane::QuadraticStateCost("bad Q", Q, 1);
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad Q"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("positive semi-definite"), std::string::npos);
  }
  EXPECT_THROW(octane::QuadraticStateCost("bad", Matrix::Ones(2, 3), 1), octane::Error);
}

TEST(CostSum, WeightsAddUpAndDimensionsAreChecked) {
  octane::CostSum sum("stage", 2, 1);
  sum.add(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(2, 2), 1), 2.0);
  sum.add(std::make_unique<octane::QuadraticInputCost>("u", 2, Matrix::Identity(1, 1)), 3.0);
  auto d = sum.makeWorkspace();
  Vector x = Vector::Ones(2), u = Vector::Ones(1), xr = Vector::Zero(2), ur = Vector::Zero(1);
  sum.calcDiff(x, u, xr, ur, *d);
  EXPECT_NEAR(d->value, 2.0 * 1.0 + 3.0 * 0.5, 1e-14);
  EXPECT_TRUE(sum.dependsOnInput());
  const auto check = octane::checkDerivatives(sum, x, u, xr, ur);
  EXPECT_TRUE(check.passed) << check.worst;

  try {
    sum.add(std::make_unique<octane::QuadraticStateCost>("wrong size", Matrix::Identity(3, 3), 1));
    FAIL() << "expected octane::Error";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("wrong size"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      sum.add(std::make_unique<octane::QuadraticInputCost>("neg", 2, Matrix::Identity(1, 1)), -1.0),
      octane::Error);
}

TEST(CostSum, EvaluationDoesNotAllocate) {
  octane::CostSum sum("stage", 2, 1);
  sum.add(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(2, 2), 1));
  sum.add(std::make_unique<octane::QuadraticInputCost>("u", 2, Matrix::Identity(1, 1)));
  auto d = sum.makeWorkspace();
  Vector x = Vector::Ones(2), u = Vector::Ones(1), xr = Vector::Zero(2), ur = Vector::Zero(1);
  octane::testing::AllocationCounter count;
  sum.calc(x, u, xr, ur, *d);
  sum.calcDiff(x, u, xr, ur, *d);
  EXPECT_EQ(count.allocations(), 0);
}

TEST(CostTerm, WrongArgumentSizesNameTheTerm) {
  octane::QuadraticStateCost c("tracking", Matrix::Identity(2, 2), 1);
  auto d = c.makeWorkspace();
  try {
    c.calc(Vector::Zero(3), Vector::Zero(1), Vector::Zero(2), Vector::Zero(1), *d);
    FAIL();
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cost 'tracking' state x: expected size 2, got 3"),
              std::string::npos)
        << e.what();
  }
}

TEST(CostTerm, CalcGradientAgreesWithCalcDiff) {
  Matrix Q(2, 2);
  Q << 2.0, 0.5, 0.5, 1.0;
  octane::CostSum sum("sum", 2, 1);
  sum.add(std::make_unique<octane::QuadraticStateCost>("state", Q, 1), 3.0);
  sum.add(std::make_unique<octane::QuadraticInputCost>("input", 2, 0.7 * Matrix::Identity(1, 1)),
          0.5);
  const Vector x = Eigen::Vector2d(0.3, -1.2), u = Vector::Constant(1, 0.8);
  const Vector xr = Eigen::Vector2d(1.0, 0.5), ur = Vector::Constant(1, -0.2);
  for (std::size_t i = 0; i < sum.size(); ++i) {
    const octane::CostTerm& term = sum.term(i);
    auto full = term.makeWorkspace();
    auto grad = term.makeWorkspace();
    term.calcDiff(x, u, xr, ur, *full);
    term.calcGradient(x, u, xr, ur, *grad);
    EXPECT_EQ(grad->value, full->value) << term.name();
    EXPECT_EQ(grad->lx, full->lx) << term.name();
    EXPECT_EQ(grad->lu, full->lu) << term.name();
  }
  // A sum takes its terms' default (calcDiff) path.
  auto full = sum.makeWorkspace();
  auto grad = sum.makeWorkspace();
  sum.calcDiff(x, u, xr, ur, *full);
  sum.calcGradient(x, u, xr, ur, *grad);
  EXPECT_EQ(grad->lx, full->lx);
  EXPECT_EQ(grad->lu, full->lu);
  EXPECT_THROW(sum.calcGradient(Vector::Zero(3), u, xr, ur, *grad), octane::Error);
}

}  // namespace
