#include "octane/models/simple/cart_pole.hpp"

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "octane/core/error.hpp"

namespace octane::models {

namespace {

// Pivot inertia of a uniform rod of length 2 l: J = kRodInertia * m l^2.
constexpr double kRodInertia = 4.0 / 3.0;

using Mat2 = Eigen::Matrix2d;
using Vec2 = Eigen::Vector2d;

// Mass matrix, right-hand side and accelerations at one point; the derivative code reuses them.
struct Terms {
  double M, m, l, g, s, c, w, F;
  Mat2 mass;
  Mat2 mass_inv;
  Vec2 rhs;
  Vec2 acc;
};

Terms evaluate(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p) {
  Terms t;
  t.M = p[CartPole::kCartMass];
  t.m = p[CartPole::kPoleMass];
  t.l = p[CartPole::kPoleLength];
  t.g = p[CartPole::kGravity];
  t.s = std::sin(x[1]);
  t.c = std::cos(x[1]);
  t.w = x[3];
  t.F = u[0];
  const double ml = t.m * t.l;
  t.mass << t.M + t.m, -ml * t.c, -ml * t.c, kRodInertia * ml * t.l;
  // Closed-form 2x2 inverse: the determinant is m l^2 ((M + m) 4/3 - m c^2) > 0 for valid p.
  const double det = t.mass(0, 0) * t.mass(1, 1) - t.mass(0, 1) * t.mass(1, 0);
  t.mass_inv << t.mass(1, 1), -t.mass(0, 1), -t.mass(1, 0), t.mass(0, 0);
  t.mass_inv /= det;
  t.rhs << t.F - ml * t.s * t.w * t.w, ml * t.g * t.s;
  t.acc.noalias() = t.mass_inv * t.rhs;
  return t;
}

}  // namespace

void CartPoleParameters::validate() const {
  requirePositive("cart-pole parameters: cart_mass", cart_mass);
  requirePositive("cart-pole parameters: pole_mass", pole_mass);
  requirePositive("cart-pole parameters: pole_length", pole_length);
  if (!std::isfinite(gravity) || gravity < 0.0) {
    throw Error("cart-pole parameters: gravity: expected a finite value >= 0, got " +
                formatNumber(gravity));
  }
}

Vector CartPoleParameters::toVector() const {
  Vector p(CartPole::kNumParameters);
  p << cart_mass, pole_mass, pole_length, gravity;
  return p;
}

CartPole::CartPole(const CartPoleParameters& parameters)
    : ContinuousDynamics("cart-pole", 4, 1, kNumParameters), parameters_(parameters) {
  parameters_.validate();
  setNames({"cart position", "pole angle", "cart velocity", "pole angular velocity"},
           {"cart force"});
  setDefaultParameters(parameters_.toVector());
}

const std::array<std::string, CartPole::kNumParameters>& CartPole::parameterNames() {
  static const std::array<std::string, kNumParameters> names{"cart mass", "pole mass",
                                                             "pole length", "gravity"};
  return names;
}

void CartPole::checkParameters(const VectorCRef& p) const {
  // A zero or negative mass or length makes the mass matrix singular or non-physical; refuse it
  // rather than return NaN. Messages are built only on failure (no allocation otherwise).
  for (int i : {kCartMass, kPoleMass, kPoleLength}) {
    if (!(p[i] > 0.0)) {
      throw Error("model 'cart-pole' parameters p[" + std::to_string(i) + "] (" +
                  parameterNames()[static_cast<std::size_t>(i)] + "): expected > 0, got " +
                  formatNumber(p[i]));
    }
  }
}

void CartPole::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                      DynamicsData& d) const {
  checkParameters(p);
  const Terms t = evaluate(x, u, p);
  d.f << x[2], x[3], t.acc[0], t.acc[1];
}

void CartPole::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                          DynamicsData& d) const {
  checkParameters(p);
  const Terms t = evaluate(x, u, p);
  d.f << x[2], x[3], t.acc[0], t.acc[1];

  // From mass * acc = rhs: d acc / dz = mass^-1 (d rhs / dz - (d mass / dz) acc).
  auto accDerivative = [&t](const Mat2& dmass, const Vec2& drhs) -> Vec2 {
    return t.mass_inv * (drhs - dmass * t.acc);
  };
  const double ml = t.m * t.l;
  const double w2 = t.w * t.w;

  d.fx.setZero();
  d.fx(0, 2) = 1.0;
  d.fx(1, 3) = 1.0;
  {
    Mat2 dmass;
    dmass << 0.0, ml * t.s, ml * t.s, 0.0;
    const Vec2 drhs(-ml * t.c * w2, ml * t.g * t.c);
    d.fx.block<2, 1>(2, 1) = accDerivative(dmass, drhs);
  }
  d.fx.block<2, 1>(2, 3) = t.mass_inv * Vec2(-2.0 * ml * t.s * t.w, 0.0);

  d.fu.setZero();
  d.fu.block<2, 1>(2, 0) = t.mass_inv.col(0);

  d.fp.setZero();
  {
    Mat2 dmass;
    dmass << 1.0, 0.0, 0.0, 0.0;
    d.fp.block<2, 1>(2, kCartMass) = accDerivative(dmass, Vec2::Zero());
  }
  {
    Mat2 dmass;
    dmass << 1.0, -t.l * t.c, -t.l * t.c, kRodInertia * t.l * t.l;
    const Vec2 drhs(-t.l * t.s * w2, t.l * t.g * t.s);
    d.fp.block<2, 1>(2, kPoleMass) = accDerivative(dmass, drhs);
  }
  {
    Mat2 dmass;
    dmass << 0.0, -t.m * t.c, -t.m * t.c, 2.0 * kRodInertia * ml;
    const Vec2 drhs(-t.m * t.s * w2, t.m * t.g * t.s);
    d.fp.block<2, 1>(2, kPoleLength) = accDerivative(dmass, drhs);
  }
  d.fp.block<2, 1>(2, kGravity) = t.mass_inv * Vec2(0.0, ml * t.s);
}

}  // namespace octane::models
