#pragma once
/// @file
/// Robot arm, the COPS 3.0 validation problem 8 (Dolan, More, Munson, ANL/MCS-TM-273, 2004):
/// a telescopic arm of length L turning about two axes.
///
/// State x = (rho, theta, phi, rho', theta', phi') (arm extension, horizontal and vertical angle,
/// and their rates), input u = (u_rho, u_theta, u_phi), no model parameters (np = 0):
/// @code
///   L rho'' = u_rho,   I_theta theta'' = u_theta,   I_phi phi'' = u_phi,
///   I_phi = ((L - rho)^3 + rho^3) / 3,   I_theta = I_phi sin^2(phi).
/// @endcode
/// I_phi > 0 for every rho (it is L (L^2 - 3 L rho + 3 rho^2) / 3); a state with sin(phi) = 0,
/// where theta'' is undefined, raises octane::Error. The validation problem moves the arm from
/// (4.5, 0, pi/4) to (4.5, 2 pi/3, pi/4) at rest in minimum time with |u_i| <= 1; COPS reports
/// t_f = 9.14138 at nh = 200 (tests/formulations/multiple_shooting, examples/robot_arm).

#include "octane/core/dynamics.hpp"

namespace octane::models {

struct RobotArmParameters {
  double length = 5.0;  ///< L, the arm length (> 0)
  /// Throws octane::Error naming the offending field.
  void validate() const;
};

class RobotArm final : public ContinuousDynamics {
 public:
  /// Throws octane::Error when the parameters fail validate().
  explicit RobotArm(const RobotArmParameters& parameters = {});
  const RobotArmParameters& parameters() const noexcept { return parameters_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override;

 private:
  RobotArmParameters parameters_;
};

}  // namespace octane::models
