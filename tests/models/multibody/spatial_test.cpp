// The rotation vocabulary of models/multibody/spatial.hpp: exp and log (near 0 and near pi, against
// Eigen::AngleAxisd), their round trips, autodiff derivatives of log, and the ZYX Euler angles.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "octane/core/autodiff.hpp"
#include "octane/models/multibody/spatial.hpp"

namespace {

namespace mb = octane::models::multibody;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;
using mb::eulerZyx;
using mb::eulerZyxAngularAcceleration;
using mb::eulerZyxAngularVelocity;
using mb::rotationExp;
using mb::rotationLog;

constexpr double kPi = 3.14159265358979323846;

Vector3 vee(const Matrix3& S) {
  return Vector3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) / 2.0;
}

// Unit axes with mixed signs, coordinate axes and their negatives among them.
std::vector<Vector3> testAxes() {
  std::vector<Vector3> axes = {Vector3::UnitX(),         -Vector3::UnitY(),
                               Vector3::UnitZ(),         Vector3(1.0, -2.0, 0.5),
                               Vector3(-0.3, -0.4, 0.8), Vector3(-1.0, 1.0, -1.0),
                               Vector3(0.0, -1.0, 1e-3), Vector3(2.0, 1e-9, -3.0)};
  for (Vector3& a : axes) a.normalize();
  return axes;
}

// The logarithm's result as (angle, axis) must be the rotation AngleAxisd(angle, axis): compared
// by the matrices, since at pi exactly both signs of the axis are logarithms.
TEST(Spatial, RotationLogNearPiMatchesAngleAxis) {
  for (const Vector3& axis : testAxes()) {
    for (double angle : {kPi, kPi - 1e-8, kPi - 1e-4, kPi - 2e-3, 3.0}) {
      const Matrix3 R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const Vector3 phi = rotationLog<double>(R);
      EXPECT_NEAR(phi.norm(), angle, 1e-12) << "angle " << angle;
      const Matrix3 back = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
      EXPECT_LT((back - R).cwiseAbs().maxCoeff(), 1e-12) << "angle " << angle;
      // Below pi the axis is unique: it is the given one.
      if (angle < kPi) {
        EXPECT_LT((phi - angle * axis).norm(), 1e-12) << "angle " << angle;
      } else {
        EXPECT_LT(std::min((phi - angle * axis).norm(), (phi + angle * axis).norm()), 1e-12);
      }
      EXPECT_LT((rotationExp<double>(phi) - R).cwiseAbs().maxCoeff(), 1e-12) << "angle " << angle;
    }
  }
}

TEST(Spatial, RotationLogNearZeroAndRoundTrips) {
  for (const Vector3& axis : testAxes()) {
    for (double angle : {0.0, 1e-12, 1e-8, 1e-5, 1e-4, 0.3, 1.0, 2.5}) {
      const Vector3 phi = angle * axis;
      const Matrix3 R = rotationExp<double>(phi);
      EXPECT_LT((R - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).cwiseAbs().maxCoeff(),
                1e-15)
          << "angle " << angle;
      EXPECT_LT((rotationLog<double>(R) - phi).norm(), 1e-15 + 1e-13 * angle) << "angle " << angle;
    }
  }
}

TEST(Se3, ExpAndLogAreInverseIncludingNearZeroAndPi) {
  std::mt19937 rng(21);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Vector3 axis(N(rng), N(rng), N(rng));
    axis.normalize();
    const double angles[] = {1e-9, 1e-5, 0.3, 2.0, kPi - 1e-2, kPi - 1e-5, kPi - 1e-9};
    const double angle = angles[i % 7];
    const Vector3 phi = angle * axis;
    const Matrix3 R = rotationExp(phi);
    const Matrix3 R_ref = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_LT((R - R_ref).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((rotationLog(R) - phi).norm(), angle > 3.0 ? 1e-7 : 1e-13) << "angle " << angle;
  }
  EXPECT_LT(rotationLog<double>(Matrix3::Identity()).norm(), 1e-300);
}

// d log(R(x)) / dx for R(x) = exp(phi + x) by forward-mode autodiff against central differences
// of the double logarithm, away from pi; and finite derivatives at the identity.
TEST(Spatial, RotationLogAutodiffMatchesFiniteDifferences) {
  using AD = octane::AutoDiffScalarN<3>;
  for (const Vector3& axis : testAxes()) {
    for (double angle : {1e-3, 0.5, 2.0, 3.0}) {
      const Vector3 phi = angle * axis;
      mb::Vec3<AD> x;
      for (int k = 0; k < 3; ++k) x(k) = AD(phi(k), 3, k);
      const mb::Vec3<AD> log_ad = rotationLog<AD>(rotationExp<AD>(x));
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        const Vector3 e = h * Vector3::Unit(k);
        const Vector3 fd = (rotationLog<double>(rotationExp<double>(Vector3(phi + e))) -
                            rotationLog<double>(rotationExp<double>(Vector3(phi - e)))) /
                           (2.0 * h);
        for (int r = 0; r < 3; ++r) {
          EXPECT_NEAR(log_ad(r).derivatives()(k), fd(r), 1e-7) << "angle " << angle;
          EXPECT_NEAR(log_ad(r).value(), phi(r), 1e-12);
        }
      }
    }
  }
  // At the identity log(exp(x)) = x: the Jacobian is I, finite.
  mb::Vec3<AD> zero;
  for (int k = 0; k < 3; ++k) zero(k) = AD(0.0, 3, k);
  const mb::Vec3<AD> log0 = rotationLog<AD>(rotationExp<AD>(zero));
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(log0(r).derivatives()(k), r == k ? 1.0 : 0.0, 1e-15);
  }
}

TEST(Se3, EulerZyxAndItsRates) {
  const Vector3 ypr(0.4, -0.3, 1.1);
  const Matrix3 R_ref =
      (Eigen::AngleAxisd(ypr(0), Vector3::UnitZ()) * Eigen::AngleAxisd(ypr(1), Vector3::UnitY()) *
       Eigen::AngleAxisd(ypr(2), Vector3::UnitX()))
          .toRotationMatrix();
  EXPECT_LT((eulerZyx(ypr) - R_ref).cwiseAbs().maxCoeff(), 1e-15);
  // Angle path q(t) = ypr + rates t + acc t^2 / 2: angular velocity from dR/dt R^T by central
  // differences, angular acceleration by differences of the analytic velocity.
  const Vector3 rates(0.7, -0.2, 0.5);
  const Vector3 acc(-0.3, 0.9, 0.4);
  const auto q = [&](double t) -> Vector3 { return ypr + rates * t + 0.5 * acc * t * t; };
  const auto qd = [&](double t) -> Vector3 { return rates + acc * t; };
  const double h = 1e-6;
  const Matrix3 dR = (eulerZyx(q(h)) - eulerZyx(q(-h))) / (2 * h);
  const Vector3 w_fd = vee(dR * eulerZyx(q(0)).transpose());
  EXPECT_LT((eulerZyxAngularVelocity(ypr, rates) - w_fd).norm(), 1e-8);
  const Vector3 dw_fd =
      (eulerZyxAngularVelocity(q(h), qd(h)) - eulerZyxAngularVelocity(q(-h), qd(-h))) / (2 * h);
  EXPECT_LT((eulerZyxAngularAcceleration(ypr, rates, acc) - dw_fd).norm(), 1e-8);
}

}  // namespace
