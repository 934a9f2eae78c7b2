#pragma once
/// @file
/// A fixed-base robot from its URDF as a ContinuousDynamics: state x = (q, qdot), input u the
/// joint torques (forces for prismatic joints), x' = (qdot, M(q)^-1 (u - c(q, qdot) - D qdot)),
/// with M the joint-space mass matrix, c the Coriolis, centrifugal and gravity forces and D the
/// joints' viscous damping. Jacobians are exact: the inverse dynamics are differentiated by
/// forward-mode autodiff in chunks of 20 directions, and d qddot/dz = -M^-1 d(RNEA)/dz at the
/// computed qddot.

#include <filesystem>
#include <memory>

#include "octane/core/dynamics.hpp"
#include "octane/models/urdf/urdf_robot.hpp"

namespace octane::models::urdf {

class UrdfModel final : public ContinuousDynamics {
 public:
  /// Throws octane::Error for a robot without moving joints.
  explicit UrdfModel(UrdfRobot robot);
  /// loadUrdf(file, options) as a model.
  explicit UrdfModel(const std::filesystem::path& file, const UrdfOptions& options = {});

  const UrdfRobot& robot() const noexcept { return robot_; }
  const multibody::KinematicTree& tree() const noexcept { return robot_.tree; }
  int nq() const noexcept { return robot_.tree.nq(); }

  /// Box limits of the state (position limits, +-velocity limits; +-inf where none) and of the
  /// input (+-effort limits).
  Vector stateLower() const;
  Vector stateUpper() const;
  Vector inputLower() const;
  Vector inputUpper() const;
  /// The joint forces that hold the robot still at q (gravity compensation), size nq.
  Vector gravityForces(const VectorCRef& q) const;

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override;
  std::unique_ptr<DynamicsData> doMakeWorkspace() const override;

 private:
  UrdfRobot robot_;
  Vector damping_;
};

}  // namespace octane::models::urdf
