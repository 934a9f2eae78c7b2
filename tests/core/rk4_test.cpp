#include "octane/core/rk4.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <Eigen/LU>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane {
namespace {

// theta' = omega, omega' = -(g / L) sin(theta) - c omega + u with p = (L, c, u).
class Pendulum final : public OdeSystem {
 public:
  int nx() const override { return 2; }
  int np() const override { return 3; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot[0] = x[1];
    xdot[1] = -(9.81 / p[0]) * std::sin(x[0]) - p[1] * x[1] + p[2];
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef& x, const VectorCRef& p, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x << 0.0, 1.0, -(9.81 / p[0]) * std::cos(x[0]), -p[1];
    J_p << 0.0, 0.0, 0.0, (9.81 / (p[0] * p[0])) * std::sin(x[0]), -x[1], 1.0;
  }
};

// x' = A x + B p + c t: linear, explicitly time-dependent (checks the stage times).
class Linear final : public OdeSystem {
 public:
  Linear() : A(3, 3), B(3, 2), c(3) {
    A << -0.5, 2.0, 0.3, -1.5, -0.2, 0.7, 0.4, -0.6, -1.0;
    B << 1.0, 0.0, 0.5, -1.0, 0.0, 2.0;
    c << 0.2, -0.1, 0.3;
  }
  int nx() const override { return 3; }
  int np() const override { return 2; }
  void rhs(double t, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot.noalias() = A * x;
    xdot.noalias() += B * p;
    xdot += t * c;
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x = A;
    J_p = B;
  }
  Matrix A, B;
  Vector c;
};

// q'' = 6 t: q = q0 + v0 t + t^3, a cubic, which RK4 integrates exactly.
class Cubic final : public OdeSystem {
 public:
  int nx() const override { return 2; }
  void rhs(double t, const VectorCRef& x, const VectorCRef&, VectorRef xdot) override {
    xdot[0] = x[1];
    xdot[1] = 6.0 * t;
  }
};

class NanAfter final : public OdeSystem {
 public:
  int nx() const override { return 1; }
  void rhs(double t, const VectorCRef& x, const VectorCRef&, VectorRef xdot) override {
    xdot[0] = t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : -x[0];
  }
};

double mixedError(const Matrix& a, const Matrix& b) {
  return ((a - b).array().abs() / b.array().abs().max(1.0)).maxCoeff();
}

TEST(Rk4, CubicSolutionIsExact) {
  Cubic ode;
  Rk4Integrator rk4(ode, {.substeps = 3});
  Vector x(2);
  x << 0.5, -1.0;
  rk4.integrate(1.0, 2.5, x, Vector());
  // q(t) = q(1) + v(1)(t - 1) + (t^3 - 1) - 3 (t - 1) with q'' = 6 t from t = 1.
  const double T = 1.5;
  EXPECT_NEAR(x[0], 0.5 - 1.0 * T + (2.5 * 2.5 * 2.5 - 1.0) - 3.0 * T, 1e-12);
  EXPECT_NEAR(x[1], -1.0 + 3.0 * (2.5 * 2.5 - 1.0), 1e-12);
  EXPECT_EQ(rk4.rhsEvaluations(), 12);
}

// Halving h must divide the global error by ~2^4 = 16 (the pendulum is smooth and h small).
TEST(Rk4, FourthOrderConvergence) {
  Pendulum ode;
  Vector p(3);
  p << 1.0, 0.3, 0.2;
  Vector x0(2);
  x0 << 1.0, 0.0;
  auto solve = [&](int n) {
    Rk4Integrator rk4(ode, {.substeps = n});
    Vector x = x0;
    rk4.integrate(0.0, 2.0, x, p);
    return x;
  };
  const Vector reference = solve(20000);
  const double e1 = (solve(50) - reference).norm();
  const double e2 = (solve(100) - reference).norm();
  EXPECT_GT(e1 / e2, 14.0);
  EXPECT_LT(e1 / e2, 18.0);
}

// The sensitivities are the exact derivatives of the discrete RK4 map, so central differences of
// that (smooth) map agree up to O(h^2) = 1e-10 truncation and 1e-16/1e-5 = 1e-11 rounding: 1e-6
// relative leaves margin, yet a wrong stage term (errors of order h = 0.05) fails by far.
TEST(Rk4, SensitivitiesMatchFiniteDifferencesAllDirections) {
  Pendulum ode;
  Rk4Integrator rk4(ode, {.substeps = 40});
  Vector x0(2), p(3);
  x0 << 0.8, -0.4;
  p << 1.3, 0.25, 0.6;
  Vector x = x0;
  Matrix S_x(2, 2), S_p(2, 3);
  rk4.integrateWithSensitivities(0.2, 2.2, x, p, S_x, S_p);
  Vector x_plain = x0;
  rk4.integrate(0.2, 2.2, x_plain, p);
  EXPECT_LT((x - x_plain).norm(), 1e-14);

  const Matrix fd = flowDifferences(rk4, 0.2, 2.2, x0, p, 1e-5);  // core/finite_difference.hpp
  EXPECT_LT(mixedError(S_x, fd.leftCols(2)), 1e-6) << S_x << "\n" << fd.leftCols(2);
  EXPECT_LT(mixedError(S_p, fd.rightCols(3)), 1e-6) << S_p << "\n" << fd.rightCols(3);
}

// For a linear system the RK4 step is x+ = R x + ... with R = I + hA + (hA)^2/2 + (hA)^3/6 +
// (hA)^4/24, so S_x = R^N exactly (to rounding), whatever the forcing.
TEST(Rk4, LinearSystemSensitivityIsStepPolynomialPower) {
  Linear ode;
  const int n = 25;
  const double T = 1.7, h = T / n;
  Rk4Integrator rk4(ode, {.substeps = n});
  Vector x(3), p(2);
  x << 1.0, -2.0, 0.5;
  p << 0.3, -0.7;
  Matrix S_x(3, 3), S_p(3, 2);
  rk4.integrateWithSensitivities(0.0, T, x, p, S_x, S_p);
  const Matrix hA = h * ode.A;
  const Matrix I = Matrix::Identity(3, 3);
  const Matrix R = I + hA + hA * hA / 2.0 + hA * hA * hA / 6.0 + hA * hA * hA * hA / 24.0;
  Matrix RN = I;
  for (int i = 0; i < n; ++i) RN = R * RN;
  EXPECT_LT(mixedError(S_x, RN), 1e-12);
  // Per step x+ = R x + Q B p (+ forcing) with R - I = A Q, so S_p = sum_k R^k Q B
  // = A^{-1}(R^N - I) B, again exact for the discrete map.
  const Matrix Sp_exact = ode.A.lu().solve((RN - I) * ode.B);
  EXPECT_LT(mixedError(S_p, Sp_exact), 1e-12);
}

TEST(Rk4, BadInputIsReported) {
  Pendulum ode;
  EXPECT_THROW(Rk4Integrator(ode, {.substeps = 0}), Error);
  try {
    Rk4Settings{.substeps = -2}.validate();
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("substeps"), std::string::npos);
  }
  Rk4Integrator rk4(ode);
  Vector x(2), p(3), bad_p(1);
  x << 0.1, 0.2;
  p << 1.0, 0.0, 0.0;
  EXPECT_THROW(rk4.integrate(0.0, 1.0, x, bad_p), Error);
  EXPECT_THROW(rk4.integrate(1.0, 0.0, x, p), Error);
  Vector nan_x = x;
  nan_x[0] = std::nan("");
  EXPECT_THROW(rk4.integrate(0.0, 1.0, nan_x, p), Error);
  Matrix S_x(2, 2), S_p(3, 3);
  EXPECT_THROW(rk4.integrateWithSensitivities(0.0, 1.0, x, p, S_x, S_p), Error);

  NanAfter failing;
  Rk4Integrator rk4_failing(failing, {.substeps = 10});
  Vector y(1);
  y << 1.0;
  try {
    rk4_failing.integrate(0.0, 1.0, y, Vector());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t = 0.5"), std::string::npos) << e.what();
  }
  Cubic no_jacobians;
  Rk4Integrator rk4_plain(no_jacobians);
  Vector z(2);
  z.setZero();
  Matrix Sz(2, 2), Sp0(2, 0);
  EXPECT_THROW(rk4_plain.integrateWithSensitivities(0.0, 1.0, z, Vector(), Sz, Sp0), Error);
}

TEST(Rk4, NoAllocation) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  Pendulum ode;
  Rk4Integrator rk4(ode, {.substeps = 5});
  Vector x(2), p(3);
  x << 0.3, 0.1;
  p << 1.0, 0.1, 0.0;
  Matrix S_x(2, 2), S_p(2, 3);
  Linear linear;
  Rk4Integrator rk4_linear(linear, {.substeps = 5});
  Vector y = Vector::Ones(3), q = Vector::Ones(2);
  Matrix T_x(3, 3), T_p(3, 2);
  octane::testing::AllocationCounter count;
  rk4.integrate(0.0, 0.1, x, p);
  rk4.integrateWithSensitivities(0.1, 0.2, x, p, S_x, S_p);
  rk4_linear.integrate(0.0, 0.1, y, q);
  rk4_linear.integrateWithSensitivities(0.1, 0.2, y, q, T_x, T_p);
  EXPECT_EQ(count.allocations(), 0);
}

// Through the Integrator interface (what transcriptions see), made by rk4Integrator(): the same
// numbers as the direct calls, bit for bit.
TEST(Rk4, FactoryIntegratorThroughTheInterfaceMatchesDirectCalls) {
  Pendulum ode;
  const std::unique_ptr<Integrator> made = rk4Integrator({.substeps = 7})(ode);
  ASSERT_NE(made, nullptr);
  Integrator& integrator = *made;
  EXPECT_EQ(integrator.name(), "rk4");
  EXPECT_EQ(integrator.nx(), 2);
  EXPECT_EQ(integrator.np(), 3);
  EXPECT_TRUE(integrator.supportsSensitivities());
  Rk4Integrator direct(ode, {.substeps = 7});
  Vector p(3);
  p << 0.8, 0.2, 0.4;
  Vector x_i = (Vector(2) << 0.7, -0.3).finished(), x_d = x_i;
  integrator.integrate(0.0, 0.9, x_i, p);
  direct.integrate(0.0, 0.9, x_d, p);
  EXPECT_EQ(x_i, x_d);
  Matrix Sx_i(2, 2), Sp_i(2, 3), Sx_d(2, 2), Sp_d(2, 3);
  integrator.integrateWithSensitivities(0.9, 1.4, x_i, p, Sx_i, Sp_i);
  direct.integrateWithSensitivities(0.9, 1.4, x_d, p, Sx_d, Sp_d);
  EXPECT_EQ(x_i, x_d);
  EXPECT_EQ(Sx_i, Sx_d);
  EXPECT_EQ(Sp_i, Sp_d);

  Cubic no_jacobians;
  EXPECT_FALSE(rk4Integrator()(no_jacobians)->supportsSensitivities());
}

TEST(Rk4, FactoryValidatesSettingsWhenCalled) {
  try {
    (void)rk4Integrator({.substeps = 0});
    FAIL() << "expected octane::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Rk4Settings.substeps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace octane
