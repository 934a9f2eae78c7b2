#include "octane/formulations/stage1/se3.hpp"

#include <algorithm>
#include <cmath>

namespace octane::formulations {

Matrix3 skew(const Vector3& w) {
  Matrix3 S;
  S << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return S;
}

Matrix3 rotationExp(const Vector3& phi) {
  const double theta2 = phi.squaredNorm();
  const double theta = std::sqrt(theta2);
  // Series below 1e-4 keep full precision where sin(theta)/theta and (1-cos)/theta^2 cancel.
  double a;
  double b;
  if (theta < 1e-4) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  const Matrix3 S = skew(phi);
  return Matrix3::Identity() + a * S + b * S * S;
}

Vector3 rotationLog(const Matrix3& R) {
  const Vector3 vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(theta) n
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double theta = std::acos(c);
  if (theta < 1e-4) {
    return 0.5 * (1.0 + theta * theta / 6.0) * vee;
  }
  if (theta < 3.14159265358979323846 - 1e-3) {
    return theta / (2.0 * std::sin(theta)) * vee;
  }
  // Near pi, sin(theta) carries no precision: take the axis from the symmetric part
  // (R + R^T)/2 - cos(theta) I = (1 - cos(theta)) n n^T and its sign from vee.
  const Matrix3 nn = (0.5 * (R + R.transpose()) - c * Matrix3::Identity()) / (1.0 - c);
  Eigen::Index k = 0;
  nn.diagonal().maxCoeff(&k);
  Vector3 n = nn.col(k) / std::sqrt(std::max(nn(k, k), 1e-300));
  n.normalize();
  if (n.dot(vee) < 0.0) n = -n;
  return theta * n;
}

namespace {
Matrix3 rotZ(double a) {
  Matrix3 R;
  R << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  return R;
}
Matrix3 rotY(double a) {
  Matrix3 R;
  R << std::cos(a), 0.0, std::sin(a), 0.0, 1.0, 0.0, -std::sin(a), 0.0, std::cos(a);
  return R;
}
Matrix3 rotX(double a) {
  Matrix3 R;
  R << 1.0, 0.0, 0.0, 0.0, std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a);
  return R;
}
}  // namespace

Matrix3 eulerZyx(const Vector3& ypr) { return rotZ(ypr(0)) * rotY(ypr(1)) * rotX(ypr(2)); }

Vector3 eulerZyxAngularVelocity(const Vector3& ypr, const Vector3& rates) {
  // w = yaw' e_z + pitch' Rz e_y + roll' Rz Ry e_x.
  const Matrix3 Rz = rotZ(ypr(0));
  const Matrix3 Rzy = Rz * rotY(ypr(1));
  return rates(0) * Vector3::UnitZ() + rates(1) * Rz.col(1) + rates(2) * Rzy.col(0);
}

Vector3 eulerZyxAngularAcceleration(const Vector3& ypr, const Vector3& rates, const Vector3& acc) {
  // Differentiating w: the axis Rz e_y turns at yaw' e_z, the axis Rz Ry e_x at
  // yaw' e_z + pitch' Rz e_y.
  const Matrix3 Rz = rotZ(ypr(0));
  const Matrix3 Rzy = Rz * rotY(ypr(1));
  const Vector3 w_z = rates(0) * Vector3::UnitZ();
  const Vector3 w_zy = w_z + rates(1) * Rz.col(1);
  return acc(0) * Vector3::UnitZ() + acc(1) * Rz.col(1) + rates(1) * w_z.cross(Rz.col(1)) +
         acc(2) * Rzy.col(0) + rates(2) * w_zy.cross(Rzy.col(0));
}

void attachedMotion(const RigidMotion& body, const Pose& attached, RigidMotion& out) {
  const Vector3 r = body.pose.R * attached.p;
  const Vector3 w = body.velocity.head<3>();
  const Vector3 dw = body.acceleration.head<3>();
  out.pose.R = body.pose.R * attached.R;
  out.pose.p = body.pose.p + r;
  out.velocity.head<3>() = w;
  out.velocity.tail<3>() = body.velocity.tail<3>() + w.cross(r);
  out.acceleration.head<3>() = dw;
  out.acceleration.tail<3>() = body.acceleration.tail<3>() + dw.cross(r) + w.cross(w.cross(r));
}

}  // namespace octane::formulations
