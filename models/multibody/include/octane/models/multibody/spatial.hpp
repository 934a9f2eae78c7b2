#pragma once
/// @file
/// Spatial algebra for rigid bodies, generic over the scalar type (double or an autodiff scalar).
///
/// Conventions used throughout octane::models::multibody:
/// - A spatial motion (twist, acceleration) is a 6-vector (angular; linear); the linear part is the
///   velocity of the point at the origin of the frame the vector is expressed in.
/// - A spatial force (wrench) is a 6-vector (moment; force), the moment taken about that origin.
/// - Transform (R, p) is the pose of a frame B in a frame A: x_A = R x_B + p.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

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

/// The rotation vector (axis times angle) of a rotation matrix: log(R), valid for angles < pi.
template <typename S>
Vec3<S> rotationLog(const Mat3<S>& R) {
  using std::sin;
  using std::sqrt;
  const Vec3<S> w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const S sin2 = w.squaredNorm();  // (2 sin(angle))^2
  // Below this the series angle/(2 sin angle) = 1/2 + O(angle^2) is exact in double; it also keeps
  // autodiff derivatives finite at the identity.
  if (sin2 < S(1e-20)) return S(0.5) * w;
  const S angle = atan2Scalar(S(S(0.5) * sqrt(sin2)), S((R.trace() - S(1)) / S(2)));
  return (angle / (S(2) * sin(angle))) * w;
}

}  // namespace octane::models::multibody
