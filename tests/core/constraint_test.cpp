#include "octane/core/constraint.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"

namespace {

using octane::Matrix;
using octane::Vector;

TEST(Constraint, BoundsAndLinearTermsEvaluate) {
  octane::InputBounds ub("force limits", 2, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
  auto d = ub.makeWorkspace();
  Vector x(2), u(1);
  x << 0.3, -0.2;
  u << 0.7;
  ub.calcDiff(x, u, *d);
  EXPECT_DOUBLE_EQ(d->g[0], 0.7);
  EXPECT_EQ(ub.kind(), octane::ConstraintKind::InputBounds);
  EXPECT_EQ(ub.rowName(0), "force limits[0]");

  Matrix C(1, 2), D(1, 1);
  C << 1.0, 2.0;
  D << -1.0;
  octane::LinearConstraint lin("mix", C, D, Vector::Zero(1), Vector::Zero(1));
  auto dl = lin.makeWorkspace();
  lin.calc(x, u, *dl);
  EXPECT_NEAR(dl->g[0], 0.3 - 0.4 - 0.7, 1e-15);
  EXPECT_TRUE(octane::checkDerivatives(lin, x, u).passed);
}

TEST(Constraint, NonlinearTermDerivativesAreChecked) {
  auto value = [](const octane::VectorCRef& x, const octane::VectorCRef& u, octane::VectorRef g) {
    g[0] = x[0] * x[0] + std::sin(x[1]) * u[0];
  };
  auto jac = [](const octane::VectorCRef& x, const octane::VectorCRef& u, octane::VectorRef g,
                octane::MatrixRef gx, octane::MatrixRef gu) {
    g[0] = x[0] * x[0] + std::sin(x[1]) * u[0];
    gx(0, 0) = 2.0 * x[0];
    gx(0, 1) = std::cos(x[1]) * u[0];
    gu(0, 0) = std::sin(x[1]);
  };
  octane::NonlinearConstraint c("circle", 2, 1, Vector::Constant(1, -INFINITY),
                                Vector::Constant(1, 1.0), value, jac);
  Vector x(2), u(1);
  x << 0.4, 1.1;
  u << -0.3;
  const auto check = octane::checkDerivatives(c, x, u);
  EXPECT_TRUE(check.passed) << check.worst;

  // A wrong Jacobian is caught and the entry is named.
  auto bad_jac = [&](const octane::VectorCRef& xx, const octane::VectorCRef& uu,
                     octane::VectorRef g, octane::MatrixRef gx, octane::MatrixRef gu) {
    jac(xx, uu, g, gx, gu);
    gx(0, 1) *= 2.0;
  };
  octane::NonlinearConstraint wrong("wrong", 2, 1, Vector::Constant(1, -INFINITY),
                                    Vector::Constant(1, 1.0), value, bad_jac);
  const auto bad = octane::checkDerivatives(wrong, x, u);
  EXPECT_FALSE(bad.passed);
  EXPECT_NE(bad.worst.find("gx(0,1)"), std::string::npos) << bad.worst;
}

TEST(Constraint, InvertedOrNanBoundsAreRejected) {
  EXPECT_THROW(
      octane::InputBounds("inverted", 2, Vector::Constant(1, 1.0), Vector::Constant(1, -1.0)),
      octane::Error);
  EXPECT_THROW(octane::InputBounds("nan", 2, Vector::Constant(1, NAN), Vector::Constant(1, 1.0)),
               octane::Error);
  EXPECT_THROW(octane::LinearConstraint("shape", Matrix::Ones(2, 2), Matrix::Ones(1, 1),
                                        Vector::Zero(2), Vector::Zero(2)),
               octane::Error);
}

}  // namespace
