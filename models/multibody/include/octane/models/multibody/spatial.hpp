#pragma once
/// @file
/// Spatial algebra for rigid bodies, generic over the scalar type (double or an autodiff scalar):
/// poses, rotations (exp, log accurate near 0 and pi, ZYX Euler angles and their rates), motions
/// and forces, inertias, and the rigid motion of a frame attached to a moving body. The one SE(3)
/// vocabulary of octane: the multibody algorithms, stage 1 of the two-stage controllers and the
/// applications all use it.
///
/// Conventions used throughout octane::models::multibody:
/// - A spatial motion (twist, acceleration) is a 6-vector (angular; linear); the linear part is the
///   velocity of the point at the origin of the frame the vector is expressed in.
/// - A spatial force (wrench) is a 6-vector (moment; force), the moment taken about that origin.
/// - Transform (R, p) is the pose of a frame B in a frame A: x_A = R x_B + p.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <unsupported/Eigen/AutoDiff>

#include "octane/core/autodiff.hpp"

namespace octane::models::multibody {

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Mat6 = Eigen::Matrix<S, 6, 6>;
template <typename S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

/// [v]x: the matrix with [v]x w = v x w.
template <typename S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> m;
  m << S(0), -v(2), v(1), v(2), S(0), -v(0), -v(1), v(0), S(0);
  return m;
}

/// Rotation by angle about a unit axis (Rodrigues), written so it also runs on autodiff scalars.
template <typename S>
Mat3<S> axisRotation(const Eigen::Vector3d& axis, const S& angle) {
  using std::cos;
  using std::sin;
  const S c = cos(angle);
  const S s = sin(angle);
  const Mat3<S> k = skew<S>(axis.cast<S>());
  return Mat3<S>::Identity() + s * k + (S(1) - c) * (k * k);
}

/// Pose of a frame B in a frame A: x_A = R x_B + p.
template <typename S>
struct Transform {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();

  static Transform identity() { return Transform{}; }
  Transform operator*(const Transform& b) const { return Transform{R * b.R, R * b.p + p}; }
  Transform inverse() const {
    Transform t;
    t.R = R.transpose();
    t.p = -(t.R * p);
    return t;
  }
  Vec3<S> apply(const Vec3<S>& x) const { return R * x + p; }
  template <typename T>
  Transform<T> cast() const {
    return Transform<T>{R.template cast<T>(), p.template cast<T>()};
  }
};

/// A motion given in A (this = pose of B in A) expressed in B, at B's origin.
template <typename S>
Vec6<S> motionToChild(const Transform<S>& X, const Vec6<S>& m) {
  Vec6<S> out;
  const Vec3<S> w = m.template head<3>();
  const Vec3<S> v = m.template tail<3>();
  out.template head<3>().noalias() = X.R.transpose() * w;
  out.template tail<3>().noalias() = X.R.transpose() * (v + w.cross(X.p));
  return out;
}

/// A motion given in B expressed in A, at A's origin.
template <typename S>
Vec6<S> motionToParent(const Transform<S>& X, const Vec6<S>& m) {
  Vec6<S> out;
  const Vec3<S> w = X.R * m.template head<3>();
  out.template head<3>() = w;
  out.template tail<3>() = X.R * m.template tail<3>() + X.p.cross(w);
  return out;
}

/// A force given in B expressed in A, moment about A's origin.
template <typename S>
Vec6<S> forceToParent(const Transform<S>& X, const Vec6<S>& f) {
  Vec6<S> out;
  const Vec3<S> fl = X.R * f.template tail<3>();
  out.template tail<3>() = fl;
  out.template head<3>() = X.R * f.template head<3>() + X.p.cross(fl);
  return out;
}

/// Motion cross motion: the derivative of m in a frame moving with twist v.
template <typename S>
Vec6<S> crossMotion(const Vec6<S>& v, const Vec6<S>& m) {
  Vec6<S> out;
  const Vec3<S> w = v.template head<3>();
  out.template head<3>() = w.cross(m.template head<3>());
  out.template tail<3>() =
      w.cross(m.template tail<3>()) + Vec3<S>(v.template tail<3>()).cross(m.template head<3>());
  return out;
}

/// Motion cross force (the dual cross product).
template <typename S>
Vec6<S> crossForce(const Vec6<S>& v, const Vec6<S>& f) {
  Vec6<S> out;
  const Vec3<S> w = v.template head<3>();
  out.template head<3>() =
      w.cross(f.template head<3>()) + Vec3<S>(v.template tail<3>()).cross(f.template tail<3>());
  out.template tail<3>() = w.cross(f.template tail<3>());
  return out;
}

/// Rigid-body inertia in some frame: mass m, first moment h = m c (c the centre of mass) and the
/// rotational inertia Ibar about the frame's origin. In this form inertias add by summation.
template <typename S>
struct Inertia {
  S m = S(0);
  Vec3<S> h = Vec3<S>::Zero();
  Mat3<S> Ibar = Mat3<S>::Zero();

  /// From mass, centre of mass and rotational inertia about the centre of mass.
  static Inertia fromCom(const S& mass, const Vec3<S>& com, const Mat3<S>& I_com) {
    Inertia in;
    in.m = mass;
    in.h = mass * com;
    const Mat3<S> cx = skew<S>(com);
    in.Ibar = I_com - mass * (cx * cx);
    return in;
  }
  Inertia& operator+=(const Inertia& o) {
    m += o.m;
    h += o.h;
    Ibar += o.Ibar;
    return *this;
  }
  /// Momentum (angular about the origin; linear) of a body moving with twist v.
  Vec6<S> apply(const Vec6<S>& v) const {
    Vec6<S> out;
    const Vec3<S> w = v.template head<3>();
    const Vec3<S> lin = v.template tail<3>();
    out.template tail<3>() = m * lin + w.cross(h);
    out.template head<3>() = Ibar * w + h.cross(lin);
    return out;
  }
  /// This inertia (given in B) expressed in A, with X the pose of B in A.
  Inertia toParent(const Transform<S>& X) const {
    Inertia out;
    out.m = m;
    const Vec3<S> Rh = X.R * h;
    out.h = Rh + m * X.p;
    // -[a][p] - [p][a] - m [p]^2 with a = R h, using [a][p] = p a^T - (a.p) I.
    const Vec3<S>& p = X.p;
    const S ap = Rh.dot(p);
    const S pp = p.dot(p);
    out.Ibar.noalias() = X.R * Ibar * X.R.transpose();
    out.Ibar.noalias() -= p * Rh.transpose() + Rh * p.transpose() + m * (p * p.transpose());
    out.Ibar.diagonal().array() += S(2) * ap + m * pp;
    return out;
  }
  /// The 6x6 matrix of apply().
  Mat6<S> matrix() const {
    Mat6<S> M;
    const Mat3<S> hx = skew<S>(h);
    M.template topLeftCorner<3, 3>() = Ibar;
    M.template topRightCorner<3, 3>() = hx;
    M.template bottomLeftCorner<3, 3>() = -hx;
    M.template bottomRightCorner<3, 3>() = m * Mat3<S>::Identity();
    return M;
  }
  template <typename T>
  Inertia<T> cast() const {
    Inertia<T> o;
    o.m = T(m);
    o.h = h.template cast<T>();
    o.Ibar = Ibar.template cast<T>();
    return o;
  }
};

/// Rotational inertia of a uniform box of the given mass and edge lengths about its centre, along
/// its edges: m/12 diag(y^2+z^2, x^2+z^2, x^2+y^2).
inline Eigen::Matrix3d boxInertia(double mass, const Eigen::Vector3d& size) {
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  return (mass / 12.0) * Eigen::Vector3d(s2(1) + s2(2), s2(0) + s2(2), s2(0) + s2(1)).asDiagonal();
}

/// atan2 that keeps an autodiff scalar's derivative type (Eigen's own atan2 for AutoDiffScalar
/// switches to a heap-allocated derivative vector).
inline double atan2Scalar(double y, double x) { return std::atan2(y, x); }
template <typename Der>
Eigen::AutoDiffScalar<Der> atan2Scalar(const Eigen::AutoDiffScalar<Der>& y,
                                       const Eigen::AutoDiffScalar<Der>& x) {
  using Plain = typename Eigen::internal::remove_all<Der>::type;
  const double r2 = y.value() * y.value() + x.value() * x.value();
  return Eigen::AutoDiffScalar<Der>(
      std::atan2(y.value(), x.value()),
      Plain((x.value() / r2) * y.derivatives() - (y.value() / r2) * x.derivatives()));
}

/// Rotation matrix of the rotation vector phi (Rodrigues): exp([phi]x). Below an angle of 1e-4 the
/// coefficients sin(t)/t and (1 - cos(t))/t^2 are their series, so it is exact near phi = 0.
template <typename S>
Mat3<S> rotationExp(const Vec3<S>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S theta2 = phi.squaredNorm();
  const S theta = sqrt(theta2);
  S a;
  S b;
  if (theta < S(1e-4)) {
    a = S(1) - theta2 / S(6);
    b = S(0.5) - theta2 / S(24);
  } else {
    a = sin(theta) / theta;
    b = (S(1) - cos(theta)) / theta2;
  }
  const Mat3<S> K = skew<S>(phi);
  return Mat3<S>::Identity() + a * K + b * K * K;
}

namespace spatial_detail {

/// Rotation vector of R when its angle is large (above kLogLargeAngle, up to pi); w = 2 sin(angle) n
/// is R's skew part and c = cos(angle) from the trace. Towards pi sin(angle) carries no precision
/// for the axis, so the axis comes from the symmetric part (R + R^T)/2 - c I = (1 - c) n n^T (its
/// largest diagonal entry's column) and its sign from w; and acos(c) none for the angle (its
/// error grows as eps / sin(angle)), so the angle is atan2(|w| / 2, c).
template <typename S>
Vec3<S> rotationLogNearPi(const Mat3<S>& R, const Vec3<S>& w, const S& c) {
  using std::sqrt;
  const Mat3<S> nn = (S(0.5) * (R + R.transpose()) - c * Mat3<S>::Identity()) / (S(1) - c);
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (valueOf(nn(i, i)) > valueOf(nn(k, k))) k = i;
  }
  Vec3<S> n = nn.col(k) / sqrt(valueOf(nn(k, k)) > 1e-300 ? nn(k, k) : S(1e-300));
  n.normalize();
  if (valueOf(n.dot(w)) < 0.0) n = -n;
  const S angle = atan2Scalar(S(S(0.5) * sqrt(w.squaredNorm())), c);
  return angle * n;
}

}  // namespace spatial_detail

/// The rotation vector (axis times angle, angle in [0, pi]) of a rotation matrix: log(R), R a
/// rotation. Accurate near 0 and near pi (to about 1e-15 at pi - 1e-8 and at pi). With w the skew
/// part of R (2 sin(angle) n):
///  - double: angle = acos((tr R - 1) / 2) clamped to [-1, 1]; below 1e-4 the result is the series
///    (1 + angle^2 / 6) w / 2, below kLogLargeAngle it is angle / (2 sin(angle)) w;
///  - an autodiff scalar: angle = atan2(|w| / 2, (tr R - 1) / 2), whose derivatives stay finite
///    (acos' derivative is infinite at the identity); w / 2 at the identity itself (finite
///    derivatives), angle / (2 sin(angle)) w below kLogLargeAngle;
///  - both, above kLogLargeAngle: the axis from the symmetric part of R, the angle from atan2 (see
///    rotationLogNearPi). At pi exactly either sign of the axis is a logarithm.
template <typename S>
Vec3<S> rotationLog(const Mat3<S>& R) {
  using std::acos;
  using std::sin;
  using std::sqrt;
  // Above this angle (rad) the axis is taken from R's symmetric part: angle / (2 sin(angle)) and
  // acos lose precision as 1 / sin(angle) towards pi.
  constexpr double kLogLargeAngle = 2.0;
  const Vec3<S> w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(angle) n
  if constexpr (std::is_same_v<S, double>) {
    const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
    const double theta = acos(c);
    if (theta < 1e-4) return 0.5 * (1.0 + theta * theta / 6.0) * w;
    if (theta < kLogLargeAngle) return theta / (2.0 * sin(theta)) * w;
    return spatial_detail::rotationLogNearPi<double>(R, w, c);
  } else {
    const S sin2 = w.squaredNorm();  // (2 sin(angle))^2
    // Below this the series angle/(2 sin angle) = 1/2 + O(angle^2) is exact in double; it also
    // keeps autodiff derivatives finite at the identity.
    if (sin2 < S(1e-20)) return S(0.5) * w;
    const S c = (R.trace() - S(1)) / S(2);
    const S angle = atan2Scalar(S(S(0.5) * sqrt(sin2)), c);
    if (valueOf(angle) < kLogLargeAngle) return (angle / (S(2) * sin(angle))) * w;
    return spatial_detail::rotationLogNearPi<S>(R, w, c);
  }
}

namespace spatial_detail {

// Rotation by a about coordinate axis k (0 = x, 1 = y, 2 = z), entry by entry: the identity with
// the plane of the other two axes (i, j) = (k + 1, k + 2) mod 3 turned, R(i, j) = -sin(a).
template <typename S>
Mat3<S> coordinateRotation(int k, const S& a) {
  using std::cos;
  using std::sin;
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  Mat3<S> R = Mat3<S>::Identity();
  R(i, i) = cos(a);
  R(i, j) = -sin(a);
  R(j, i) = sin(a);
  R(j, j) = cos(a);
  return R;
}
template <typename S>
Mat3<S> rotZ(const S& a) {
  return coordinateRotation<S>(2, a);
}
template <typename S>
Mat3<S> rotY(const S& a) {
  return coordinateRotation<S>(1, a);
}
template <typename S>
Mat3<S> rotX(const S& a) {
  return coordinateRotation<S>(0, a);
}

}  // namespace spatial_detail

/// R = Rz(yaw) Ry(pitch) Rx(roll) (intrinsic Z-Y-X, "yaw then pitch then roll").
template <typename S>
Mat3<S> eulerZyx(const Vec3<S>& yaw_pitch_roll) {
  using spatial_detail::rotX;
  using spatial_detail::rotY;
  using spatial_detail::rotZ;
  return rotZ<S>(yaw_pitch_roll(0)) * rotY<S>(yaw_pitch_roll(1)) * rotX<S>(yaw_pitch_roll(2));
}

/// World-frame angular velocity of eulerZyx(angles) when the angles change at `rates`.
template <typename S>
Vec3<S> eulerZyxAngularVelocity(const Vec3<S>& angles, const Vec3<S>& rates) {
  // w = yaw' e_z + pitch' Rz e_y + roll' Rz Ry e_x.
  const Mat3<S> Rz = spatial_detail::rotZ<S>(angles(0));
  const Mat3<S> Rzy = Rz * spatial_detail::rotY<S>(angles(1));
  return rates(0) * Vec3<S>::UnitZ() + rates(1) * Rz.col(1) + rates(2) * Rzy.col(0);
}

/// World-frame angular acceleration of eulerZyx(angles) for angle rates and accelerations.
template <typename S>
Vec3<S> eulerZyxAngularAcceleration(const Vec3<S>& angles, const Vec3<S>& rates,
                                    const Vec3<S>& accelerations) {
  // Differentiating w: the axis Rz e_y turns at yaw' e_z, the axis Rz Ry e_x at
  // yaw' e_z + pitch' Rz e_y.
  const Mat3<S> Rz = spatial_detail::rotZ<S>(angles(0));
  const Mat3<S> Rzy = Rz * spatial_detail::rotY<S>(angles(1));
  const Vec3<S> w_z = rates(0) * Vec3<S>::UnitZ();
  const Vec3<S> w_zy = w_z + rates(1) * Rz.col(1);
  const Vec3<S>& acc = accelerations;
  return acc(0) * Vec3<S>::UnitZ() + acc(1) * Rz.col(1) + rates(1) * w_z.cross(Rz.col(1)) +
         acc(2) * Rzy.col(0) + rates(2) * w_zy.cross(Rzy.col(0));
}

/// Pose, twist and acceleration of a frame, all in world coordinates, (angular; linear); the
/// linear parts are the velocity and acceleration of the frame's origin.
struct RigidMotion {
  Transform<double> pose;
  Vec6<double> velocity = Vec6<double>::Zero();
  Vec6<double> acceleration = Vec6<double>::Zero();
};

/// Motion of a frame rigidly attached to a moving body: `attached` is its pose in the body frame
/// (e.g. a grasp frame on a load). Point kinematics: v_i = v + w x r,
/// a_i = a + dw x r + w x (w x r), r = R p_attached; the angular part is the body's.
inline void attachedMotion(const RigidMotion& body, const Transform<double>& attached,
                           RigidMotion& out) {
  const Eigen::Vector3d r = body.pose.R * attached.p;
  const Eigen::Vector3d w = body.velocity.head<3>();
  const Eigen::Vector3d dw = body.acceleration.head<3>();
  out.pose.R = body.pose.R * attached.R;
  out.pose.p = body.pose.p + r;
  out.velocity.head<3>() = w;
  out.velocity.tail<3>() = body.velocity.tail<3>() + w.cross(r);
  out.acceleration.head<3>() = dw;
  out.acceleration.tail<3>() = body.acceleration.tail<3>() + dw.cross(r) + w.cross(w.cross(r));
}

}  // namespace octane::models::multibody
