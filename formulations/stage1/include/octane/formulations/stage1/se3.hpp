#pragma once
/// @file
/// Rigid-body vocabulary of stage 1 (paper eqs 18-23): rotations as rotation vectors, ZYX Euler
/// angles, poses and rigid motions. Twists and accelerations are ordered (angular; linear) as in
/// the paper's X = (Omega; V) (eq 19), both expressed in the world frame; the linear part is the
/// velocity (acceleration) of the frame's origin.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace octane::formulations {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// [w]x: skew(w) v = w x v.
Matrix3 skew(const Vector3& w);
/// Rotation matrix of the rotation vector phi (Rodrigues), exact near phi = 0.
Matrix3 rotationExp(const Vector3& phi);
/// Rotation vector of R with angle in [0, pi]; accurate near 0 and near pi. R must be a rotation.
Vector3 rotationLog(const Matrix3& R);
/// R = Rz(yaw) Ry(pitch) Rx(roll) (intrinsic Z-Y-X, "yaw then pitch then roll").
Matrix3 eulerZyx(const Vector3& yaw_pitch_roll);
/// World-frame angular velocity of eulerZyx(angles) when the angles change at `rates`.
Vector3 eulerZyxAngularVelocity(const Vector3& angles, const Vector3& rates);
/// World-frame angular acceleration of eulerZyx(angles) for angle rates and accelerations.
Vector3 eulerZyxAngularAcceleration(const Vector3& angles, const Vector3& rates,
                                    const Vector3& accelerations);

/// A frame's pose in the world: x_world = R x_frame + p.
struct Pose {
  Matrix3 R = Matrix3::Identity();
  Vector3 p = Vector3::Zero();
  /// this * other (other expressed in this frame).
  Pose operator*(const Pose& other) const { return {R * other.R, R * other.p + p}; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

/// Pose, twist and acceleration of a frame, all in world coordinates, (angular; linear).
struct RigidMotion {
  Pose pose;
  Vector6 velocity = Vector6::Zero();
  Vector6 acceleration = Vector6::Zero();
};

/// Motion of a frame rigidly attached to a moving body: `attached` is its pose in the body frame
/// (e.g. a grasp frame on the load). Point kinematics: v_i = v + w x r,
/// a_i = a + dw x r + w x (w x r), r = R p_attached; the angular part is the body's.
void attachedMotion(const RigidMotion& body, const Pose& attached, RigidMotion& out);

}  // namespace octane::formulations
