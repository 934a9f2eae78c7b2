#include "octane/models/validation/robot_arm.hpp"

#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::models {

void RobotArmParameters::validate() const {
  requirePositive("robot arm parameters: length", length);
}

namespace {
const RobotArmParameters& validated(const RobotArmParameters& p) {
  p.validate();
  return p;
}

double sinPhi(const VectorCRef& x) {
  const double s = std::sin(x[2]);
  if (s == 0.0) {
    throw Error("robot arm: sin(phi) = 0 at phi = x[2] = " + formatNumber(x[2]) +
                " (theta'' is undefined there)");
  }
  return s;
}
}  // namespace

RobotArm::RobotArm(const RobotArmParameters& parameters)
    : ContinuousDynamics("robot arm", 6, 3), parameters_(validated(parameters)) {
  setNames({"rho", "theta", "phi", "rho rate", "theta rate", "phi rate"},
           {"u_rho", "u_theta", "u_phi"});
}

void RobotArm::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                      DynamicsData& d) const {
  const double L = parameters_.length, rho = x[0];
  const double I = (std::pow(L - rho, 3) + std::pow(rho, 3)) / 3.0;
  const double s = sinPhi(x);
  d.f << x[3], x[4], x[5], u[0] / L, u[1] / (I * s * s), u[2] / I;
}

void RobotArm::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                          DynamicsData& d) const {
  doCalc(x, u, p, d);
  const double L = parameters_.length, rho = x[0];
  const double I = (std::pow(L - rho, 3) + std::pow(rho, 3)) / 3.0;
  const double dI = rho * rho - (L - rho) * (L - rho);
  const double s = std::sin(x[2]), c = std::cos(x[2]);
  d.fx.setZero();
  d.fx(0, 3) = d.fx(1, 4) = d.fx(2, 5) = 1.0;
  d.fx(4, 0) = -u[1] * dI / (I * I * s * s);
  d.fx(4, 2) = -2.0 * u[1] * c / (I * s * s * s);
  d.fx(5, 0) = -u[2] * dI / (I * I);
  d.fu.setZero();
  d.fu(3, 0) = 1.0 / L;
  d.fu(4, 1) = 1.0 / (I * s * s);
  d.fu(5, 2) = 1.0 / I;
}

}  // namespace octane::models
