#include "octane/models/simple/double_integrator.hpp"

#include "octane/core/error.hpp"

namespace octane::models {

DoubleIntegrator::DoubleIntegrator(double mass)
    : ContinuousDynamics("double integrator", 2, 1), mass_(mass) {
  requirePositive("double integrator mass", mass);
  setNames({"position", "velocity"}, {"force"});
}

void DoubleIntegrator::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                              DynamicsData& d) const {
  d.f[0] = x[1];
  d.f[1] = u[0] / mass_;
}

void DoubleIntegrator::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                                  DynamicsData& d) const {
  doCalc(x, u, p, d);
  d.fx << 0.0, 1.0, 0.0, 0.0;
  d.fu << 0.0, 1.0 / mass_;
}

}  // namespace octane::models
