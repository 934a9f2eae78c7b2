#pragma once
/// @file
/// Cart-pole: a cart on a horizontal rail, pushed by a horizontal force, carrying a pole on a
/// frictionless pivot.
///
/// The pole is a **uniform rod** of mass m and length 2 l, so l is the distance from the pivot to
/// its centre of mass and its inertia about the centre of mass is m l^2 / 3 (about the pivot:
/// J = 4/3 m l^2).
///
/// State x = (cart position [m], pole angle theta [rad], cart velocity [m/s], pole angular
/// velocity [rad/s]); theta = 0 is the pole upright and theta grows counter-clockwise (viewed with
/// the positive cart axis to the right, so the pole top moves towards negative positions for
/// theta > 0). Input u = (horizontal force on the cart [N], positive along the cart axis).
///
/// With s = sin(theta), c = cos(theta), M the cart mass and g gravity, Lagrange's equations give
/// @code
///   [ M + m     -m l c ] [ x''     ]   [ F - m l s theta'^2 ]
///   [ -m l c    J      ] [ theta'' ] = [ m g l s            ]
/// @endcode
/// whose determinant m l^2 ((M + m) 4/3 - m c^2) is positive for positive masses and length.
///
/// Model parameters p = (cart_mass, pole_mass, pole_length, gravity) (np = 4) with exact
/// sensitivities fp; the defaults come from CartPoleParameters. A call with a non-positive mass
/// or length in p raises octane::Error.

#include <array>
#include <string>

#include "octane/core/dynamics.hpp"

namespace octane::models {

/// Physical parameters of the cart-pole (SI units).
struct CartPoleParameters {
  double cart_mass = 1.0;    ///< M [kg], > 0
  double pole_mass = 0.1;    ///< m [kg], > 0
  double pole_length = 0.5;  ///< l [m], pivot to the pole's centre of mass, > 0
  double gravity = 9.81;     ///< g [m/s^2], finite, >= 0

  /// Throws octane::Error naming the offending field.
  void validate() const;
  /// (cart_mass, pole_mass, pole_length, gravity), the order of the model parameters p.
  Vector toVector() const;
};

class CartPole final : public ContinuousDynamics {
 public:
  /// Index of each entry of the parameter vector p.
  enum Parameter : int { kCartMass = 0, kPoleMass = 1, kPoleLength = 2, kGravity = 3 };
  static constexpr int kNumParameters = 4;

  /// Throws octane::Error when the parameters fail validate().
  explicit CartPole(const CartPoleParameters& parameters = {});

  const CartPoleParameters& parameters() const noexcept { return parameters_; }
  /// Names of the entries of p, in order ("cart mass", ...).
  static const std::array<std::string, kNumParameters>& parameterNames();

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override;

 private:
  void checkParameters(const VectorCRef& p) const;

  CartPoleParameters parameters_;
};

}  // namespace octane::models
