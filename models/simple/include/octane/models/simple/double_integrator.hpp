#pragma once
/// @file
/// Double integrator: a point mass m on a line pushed by a force, x = (position, velocity),
/// u = (force), x' = (v, u / m).

#include "octane/core/dynamics.hpp"

namespace octane::models {

class DoubleIntegrator final : public ContinuousDynamics {
 public:
  /// Throws octane::Error for a non-positive mass.
  explicit DoubleIntegrator(double mass = 1.0);
  double mass() const noexcept { return mass_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override;

 private:
  double mass_;
};

}  // namespace octane::models
