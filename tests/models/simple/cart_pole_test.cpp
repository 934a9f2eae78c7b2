#include "octane/models/simple/cart_pole.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"

namespace {

using octane::Vector;
using octane::models::CartPole;
using octane::models::CartPoleParameters;

Vector state(double pos, double theta, double vel, double omega) {
  Vector x(4);
  x << pos, theta, vel, omega;
  return x;
}

Vector force(double f) { return Vector::Constant(1, f); }

// Rates from the model, used to integrate without any octane integrator (classic RK4 by hand).
Vector rates(const CartPole& model, const Vector& x, const Vector& u) {
  auto d = model.makeWorkspace();
  model.calc(x, u, *d);
  return d->f;
}

Vector rk4Step(const CartPole& model, const Vector& x, const Vector& u, double h) {
  const Vector k1 = rates(model, x, u);
  const Vector k2 = rates(model, x + 0.5 * h * k1, u);
  const Vector k3 = rates(model, x + 0.5 * h * k2, u);
  const Vector k4 = rates(model, x + h * k3, u);
  return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Total energy of cart and uniform rod, written from the kinematics of the pole's centre of mass
// (x - l sin(theta), l cos(theta)), independently of the equations of motion in the model.
double energy(const CartPoleParameters& p, const Vector& x) {
  const double vx = x[2] - p.pole_length * std::cos(x[1]) * x[3];
  const double vy = -p.pole_length * std::sin(x[1]) * x[3];
  const double inertia_cm = p.pole_mass * p.pole_length * p.pole_length / 3.0;
  return 0.5 * p.cart_mass * x[2] * x[2] + 0.5 * p.pole_mass * (vx * vx + vy * vy) +
         0.5 * inertia_cm * x[3] * x[3] + p.pole_mass * p.gravity * p.pole_length * std::cos(x[1]);
}

// Horizontal momentum of the system; conserved when no force acts on the cart.
double momentum(const CartPoleParameters& p, const Vector& x) {
  return p.cart_mass * x[2] + p.pole_mass * (x[2] - p.pole_length * std::cos(x[1]) * x[3]);
}

TEST(CartPole, DimensionsNamesAndDefaults) {
  const CartPole model;
  EXPECT_EQ(model.nx(), 4);
  EXPECT_EQ(model.nu(), 1);
  EXPECT_EQ(model.np(), 4);
  EXPECT_EQ(model.stateNames()[1], "pole angle");
  EXPECT_EQ(model.inputNames()[0], "cart force");
  EXPECT_EQ(CartPole::parameterNames()[CartPole::kPoleLength], "pole length");
  Vector expected(4);
  expected << 1.0, 0.1, 0.5, 9.81;
  EXPECT_EQ(model.defaultParameters(), expected);
}

TEST(CartPole, UprightAndHangingAreEquilibria) {
  const CartPole model;
  auto d = model.makeWorkspace();
  model.calc(state(0.3, 0.0, 0.0, 0.0), force(0.0), *d);
  EXPECT_EQ(d->f.norm(), 0.0);
  model.calc(state(-1.0, M_PI, 0.0, 0.0), force(0.0), *d);
  EXPECT_LT(d->f.norm(), 1e-14);  // sin(pi) is 1.2e-16, not 0
}

TEST(CartPole, SignConventions) {
  const CartPole model;
  auto d = model.makeWorkspace();
  // Tilted counter-clockwise from upright, the pole keeps falling counter-clockwise.
  model.calc(state(0.0, 0.1, 0.0, 0.0), force(0.0), *d);
  EXPECT_GT(d->f[3], 0.0);
  // Pushing the cart forwards leaves the pole behind, which is a counter-clockwise rotation.
  model.calc(state(0.0, 0.0, 0.0, 0.0), force(1.0), *d);
  EXPECT_GT(d->f[2], 0.0);
  EXPECT_GT(d->f[3], 0.0);
}

TEST(CartPole, UprightLinearisationMatchesClosedForm) {
  // At theta = 0: D0 = (M + m) J - (m l)^2 with J = 4/3 m l^2, and
  //   x''     = (m l * m g l theta + J F) / D0,
  //   theta'' = ((M + m) m g l theta + m l F) / D0.
  const CartPoleParameters p;
  const CartPole model(p);
  auto d = model.makeWorkspace();
  model.calcDiff(state(0.0, 0.0, 0.0, 0.0), force(0.0), *d);
  const double M = p.cart_mass, m = p.pole_mass, l = p.pole_length, g = p.gravity;
  const double J = 4.0 / 3.0 * m * l * l;
  const double D0 = (M + m) * J - m * m * l * l;
  EXPECT_NEAR(d->fx(2, 1), m * l * m * g * l / D0, 1e-14);
  EXPECT_NEAR(d->fx(3, 1), (M + m) * m * g * l / D0, 1e-14);
  EXPECT_NEAR(d->fu(2, 0), J / D0, 1e-14);
  EXPECT_NEAR(d->fu(3, 0), m * l / D0, 1e-14);
  EXPECT_EQ(d->fx(0, 2), 1.0);
  EXPECT_EQ(d->fx(1, 3), 1.0);
  EXPECT_EQ(d->fx(2, 3), 0.0);
}

TEST(CartPole, FreeMotionConservesEnergyAndMomentum) {
  // Released at 1 rad with some velocity: RK4 with a small step must conserve both invariants of
  // the unforced system. This checks the equations of motion against the kinematics above.
  CartPoleParameters p;
  p.cart_mass = 0.7;
  p.pole_mass = 0.3;
  p.pole_length = 0.4;
  const CartPole model(p);
  Vector x = state(0.0, 1.0, 0.2, -0.5);
  const double e0 = energy(p, x);
  const double m0 = momentum(p, x);
  for (int k = 0; k < 2000; ++k) x = rk4Step(model, x, force(0.0), 1e-3);
  EXPECT_NEAR(energy(p, x), e0, 1e-9 * std::max(1.0, std::abs(e0)));
  EXPECT_NEAR(momentum(p, x), m0, 1e-10);
  // A constant force changes momentum at exactly that rate.
  Vector y = state(0.0, 0.5, 0.0, 0.0);
  const double my0 = momentum(p, y);
  for (int k = 0; k < 1000; ++k) y = rk4Step(model, y, force(2.0), 1e-3);
  EXPECT_NEAR(momentum(p, y) - my0, 2.0 * 1.0, 1e-9);
}

TEST(CartPole, AnalyticJacobiansIncludingParameters) {
  CartPoleParameters p;
  p.gravity = 3.7;  // exercise a non-default parameter vector too
  const CartPole model;
  const Vector pv = p.toVector();
  for (const Vector& x :
       {state(0.0, 0.0, 0.0, 0.0), state(0.4, 2.5, -1.0, 3.0), state(-2.0, -0.7, 0.5, -4.0)}) {
    const auto check = octane::checkDerivatives(model, x, force(1.3), pv);
    EXPECT_TRUE(check.passed) << check.worst;
    EXPECT_LT(check.max_error, 1e-7) << check.worst;
  }
}

TEST(CartPole, ParametersAreValidated) {
  CartPoleParameters p;
  p.pole_length = 0.0;
  EXPECT_THROW(p.validate(), octane::Error);
  EXPECT_THROW(CartPole{p}, octane::Error);
  p = {};
  p.gravity = -1.0;
  EXPECT_THROW(p.validate(), octane::Error);
  p = {};
  p.cart_mass = NAN;
  try {
    p.validate();
    FAIL() << "NaN cart mass accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cart_mass"), std::string::npos) << e.what();
  }
}

TEST(CartPole, NonPhysicalParameterVectorIsRefused) {
  const CartPole model;
  auto d = model.makeWorkspace();
  Vector pv = model.defaultParameters();
  pv[CartPole::kPoleMass] = 0.0;
  try {
    model.calc(state(0.0, 0.1, 0.0, 0.0), force(0.0), pv, *d);
    FAIL() << "zero pole mass accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("pole mass"), std::string::npos) << e.what();
  }
  pv = model.defaultParameters();
  pv[CartPole::kCartMass] = -1.0;
  EXPECT_THROW(model.calcDiff(state(0.0, 0.1, 0.0, 0.0), force(0.0), pv, *d), octane::Error);
}

}  // namespace
