#include "octane/core/nlp.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>

#include "../solvers/ipopt/nlp_test_problems.hpp"
#include "octane/core/error.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Vector;
using octane::VectorCRef;
using octane::VectorRef;

using octane::testing::messageOf;

// A configurable problem so that each bad declaration can be tried in isolation.
class Configurable final : public octane::NlpProblem {
 public:
  Configurable(int n, int m) : NlpProblem("configurable", n, m) {}
  using NlpProblem::setConstraintBounds;
  using NlpProblem::setHessianPattern;
  using NlpProblem::setJacobianPattern;
  using NlpProblem::setVariableBounds;
  int new_points = 0;

 protected:
  void doNewPoint(const VectorCRef&) override { ++new_points; }
  double doObjective(const VectorCRef& x) override { return x.sum(); }
  void doGradient(const VectorCRef&, VectorRef grad) override { grad.setOnes(); }
  void doConstraints(const VectorCRef& x, VectorRef g) override { g.setConstant(x[0]); }
  void doJacobianValues(const VectorCRef&, VectorRef v) override { v.setOnes(); }
};

// g = x0 * x1 but the pattern forgets d g / d x1: the checker must notice.
class MissingJacobianEntry final : public octane::NlpProblem {
 public:
  MissingJacobianEntry() : NlpProblem("missing entry", 2, 1) { setJacobianPattern({{0, 0}}); }

 protected:
  double doObjective(const VectorCRef& x) override { return x.squaredNorm(); }
  void doGradient(const VectorCRef& x, VectorRef grad) override { grad = 2.0 * x; }
  void doConstraints(const VectorCRef& x, VectorRef g) override { g[0] = x[0] * x[1]; }
  void doJacobianValues(const VectorCRef& x, VectorRef v) override { v[0] = x[1]; }
};

TEST(NlpProblem, DerivativesOfTestProblemsMatchFiniteDifferences) {
  octane::testing::Hs071 hs071;
  const auto c1 = octane::checkDerivatives(hs071, Eigen::Vector4d(1.3, 4.1, 3.7, 1.9),
                                           Eigen::Vector2d(-0.7, 0.4));
  EXPECT_TRUE(c1.passed) << c1.worst;
  EXPECT_LT(c1.max_error, 1e-6);
  octane::testing::ActiveBoundProblem active;
  EXPECT_TRUE(octane::checkDerivatives(active, Eigen::Vector2d(0.3, 0.8), Vector::Ones(1)).passed);
  octane::testing::InfeasibleProblem infeasible;
  const auto c3 =
      octane::checkDerivatives(infeasible, Eigen::Vector2d(0.3, -0.8), Eigen::Vector2d(2.0, -1.0));
  EXPECT_TRUE(c3.passed) << c3.worst;
}

TEST(NlpProblem, DerivativeCheckFindsAnEntryMissingFromThePattern) {
  MissingJacobianEntry broken;
  const auto check = octane::checkDerivatives(broken, Eigen::Vector2d(2.0, 3.0), Vector::Zero(1));
  EXPECT_FALSE(check.passed);
  EXPECT_NE(check.worst.find("jacobian(0,1)"), std::string::npos) << check.worst;
}

TEST(NlpProblem, RejectsInconsistentDeclarations) {
  EXPECT_NE(messageOf([] { Configurable p(0, 1); }).find("expected n >= 1"), std::string::npos);
  EXPECT_NE(messageOf([] { Configurable p(2, -1); }).find("m >= 0"), std::string::npos);
  Configurable p(2, 1);
  EXPECT_NE(messageOf([&] {
              p.setVariableBounds(Vector::Zero(3), Vector::Ones(3));
            }).find("variable lower bounds: expected size 2, got 3"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              p.setVariableBounds(Vector::Ones(2), Vector::Zero(2));
            }).find("expected lower <= upper"),
            std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(messageOf([&] {
              p.setConstraintBounds(Vector::Constant(1, nan), Vector::Ones(1));
            }).find("constraint bounds of row 0"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              p.setVariableBounds(1, Vector::Zero(2), Vector::Ones(2));
            }).find("does not fit in n = 2"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              p.setJacobianPattern({{0, 0}, {1, 0}});
            }).find("entry 1 (1, 0): expected row in [0, 1)"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              p.setJacobianPattern({{0, 1}, {0, 1}});
            }).find("duplicate"),
            std::string::npos);
  // The duplicate is named where it occurs the second time, in the order given.
  EXPECT_NE(messageOf([&] {
              p.setJacobianPattern({{0, 1}, {0, 0}, {0, 1}});
            }).find("entry 2 (0, 1): duplicate entry"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              p.setHessianPattern({{0, 1}});
            }).find("lower triangle"),
            std::string::npos);
}

TEST(NlpProblem, RejectsNonFiniteInitialGuessAndWrongSizes) {
  Configurable p(3, 1);
  p.setJacobianPattern({{0, 0}});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = messageOf([&] { p.setInitialGuess(Eigen::Vector3d(0.0, nan, 1.0)); });
  EXPECT_NE(msg.find("NLP 'configurable' initial guess: entry 1 is nan"), std::string::npos) << msg;
  EXPECT_NE(messageOf([&] { p.setInitialGuess(Vector::Zero(2)); }).find("expected size 3, got 2"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { p.objective(Vector::Zero(2)); }).find("expected x of size 3"),
            std::string::npos);
  Vector g(2);
  EXPECT_NE(messageOf([&] { p.constraints(Vector::Zero(3), g); }).find("output of size 2"),
            std::string::npos);
  Vector h(1);
  EXPECT_NE(messageOf([&] {
              p.hessianValues(Vector::Zero(3), 1.0, Vector::Zero(1), h);
            }).find("no exact Hessian"),
            std::string::npos);
  EXPECT_NO_THROW(p.validate());
}

TEST(NlpProblem, CountsAndTimesEvaluationsAndTellsTheProblemOfNewPoints) {
  Configurable p(2, 1);
  p.setJacobianPattern({{0, 0}});
  Vector x = Vector::Ones(2), grad(2), g(1), jac(1);
  p.objective(x);
  p.gradient(x, grad);
  p.constraints(x, g);
  EXPECT_EQ(p.new_points, 1);  // three calls at one point
  x[1] = 2.0;
  p.jacobianValues(x, jac);
  EXPECT_EQ(p.new_points, 2);
  EXPECT_EQ(p.stats().objective_evaluations, 1);
  EXPECT_EQ(p.stats().gradient_evaluations, 1);
  EXPECT_EQ(p.stats().constraint_evaluations, 1);
  EXPECT_EQ(p.stats().jacobian_evaluations, 1);
  EXPECT_GE(p.stats().function_time, 0.0);
  p.resetStats();
  EXPECT_EQ(p.stats().objective_evaluations, 0);
}

TEST(NlpProblem, EvaluationsDoNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  octane::testing::Hs071 p;
  Vector x = p.initialGuess(), grad(4), g(2), jac(8), hess(10), lambda = Vector::Ones(2);
  p.objective(x);  // first call remembers the point
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 3; ++k) {
    x[0] += 0.1;
    p.objective(x);
    p.gradient(x, grad);
    p.constraints(x, g);
    p.jacobianValues(x, jac);
    p.hessianValues(x, 1.0, lambda, hess);
  }
  EXPECT_EQ(count.allocations(), 0);
}

TEST(NlpProblem, ConstraintViolationNamesTheWorstRow) {
  octane::testing::Hs071 p;
  const Eigen::Vector4d x(1.0, 2.0, 2.0, 1.0);  // product 4 < 25, sum of squares 10 != 40
  Vector g(2);
  p.constraints(x, g);
  std::string worst;
  const double v = octane::constraintViolation(p, x, g, &worst);
  EXPECT_DOUBLE_EQ(v, 30.0);
  EXPECT_NE(worst.find("constraint 1 'sum of squares = 40' = 10 below lower bound 40"),
            std::string::npos)
      << worst;
  EXPECT_DOUBLE_EQ(octane::constraintViolation(p, octane::testing::Hs071::solution(),
                                               Eigen::Vector2d(25.0, 40.0)),
                   0.0);
}

}  // namespace
