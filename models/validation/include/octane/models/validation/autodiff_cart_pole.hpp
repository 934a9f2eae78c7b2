#pragma once
/// @file
/// The cart-pole of octane/models/cart_pole.hpp written once, templated on the scalar, as a user
/// would write a model for octane/core/autodiff.hpp: the same equations (a uniform rod of length
/// 2 l pivoting on a cart, state (cart position, pole angle, cart velocity, pole angular
/// velocity), input the cart force, parameters (cart mass, pole mass, pole half-length,
/// gravity)), with every derivative by forward-mode automatic differentiation. The tests prove
/// it equal to the hand-written model, and the benchmark compares the two derivative paths.

#include <cmath>
#include <memory>

#include <Eigen/Core>

#include "octane/core/autodiff.hpp"

namespace octane::models {

struct CartPoleEquations {
  template <class S>
  void operator()(const Eigen::Matrix<S, 4, 1>& x, const Eigen::Matrix<S, 1, 1>& u,
                  const Eigen::Matrix<S, 4, 1>& p, Eigen::Matrix<S, 4, 1>& xdot) const {
    using std::cos;
    using std::sin;
    const S M = p[0], m = p[1], l = p[2], g = p[3];
    const S s = sin(x[1]);
    const S c = cos(x[1]);
    const S ml = m * l;
    // Mass matrix [[a, b], [b, d]] and right-hand side (r0, r1), as in the hand-written model.
    const S a = M + m;
    const S b = -ml * c;
    const S d = (4.0 / 3.0) * ml * l;
    const S det = a * d - b * b;
    const S r0 = u[0] - ml * s * x[3] * x[3];
    const S r1 = ml * g * s;
    xdot[0] = x[2];
    xdot[1] = x[3];
    xdot[2] = (d * r0 - b * r1) / det;
    xdot[3] = (a * r1 - b * r0) / det;
  }
};

using AutoDiffCartPole = AutoDiffDynamics<4, 1, 4, CartPoleEquations>;

/// Default parameters of CartPoleParameters: cart 1 kg, pole 0.1 kg, half-length 0.5 m, g 9.81.
inline std::unique_ptr<AutoDiffCartPole> makeAutoDiffCartPole(double cart_mass = 1.0,
                                                              double pole_mass = 0.1,
                                                              double pole_length = 0.5,
                                                              double gravity = 9.81) {
  Vector p(4);
  p << cart_mass, pole_mass, pole_length, gravity;
  return std::make_unique<AutoDiffCartPole>(
      "cart-pole (autodiff)", CartPoleEquations{},
      std::vector<std::string>{"cart position", "pole angle", "cart velocity",
                               "pole angular velocity"},
      std::vector<std::string>{"cart force"}, p);
}

}  // namespace octane::models
