#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "octane/core/error.hpp"
#include "octane/formulations/stage1/impedance.hpp"
#include "octane/models/multibody/spatial.hpp"
#include "octane/formulations/stage1/weighted_ik.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace {

using namespace octane::formulations;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;
using octane::Matrix;
using octane::Vector;
using octane::models::multibody::attachedMotion;
using octane::models::multibody::rotationExp;
using octane::models::multibody::rotationLog;
using octane::models::multibody::Transform;

TEST(Impedance, LawMatchesEq18WithAndWithoutFeedForward) {
  ImpedanceSettings s;
  std::mt19937 rng(22);
  std::normal_distribution<double> N(0.0, 1.0);
  Matrix6 A = Matrix6::NullaryExpr([&] { return N(rng); });
  s.M = A * A.transpose() + Matrix6::Identity();
  RigidMotion desired;
  desired.pose.R = rotationExp(Vector3(0.1, -0.2, 0.3));
  desired.pose.p = Vector3(1, 2, 3);
  desired.velocity = Vector6::NullaryExpr([&] { return N(rng); });
  desired.acceleration = Vector6::NullaryExpr([&] { return N(rng); });
  Transform<double> actual;
  actual.R = rotationExp(Vector3(0.12, -0.18, 0.33));
  actual.p = Vector3(1.01, 1.98, 3.02);
  const Vector6 v = Vector6::NullaryExpr([&] { return N(rng); });
  Vector6 e;
  e.head<3>() = rotationLog<double>(desired.pose.R * actual.R.transpose());
  e.tail<3>() = desired.pose.p - actual.p;
  const Vector6 literal = s.M.inverse() * (s.B * (desired.velocity - v) + s.K * e);
  Vector6 a;
  ImpedanceLaw(s).commandedAcceleration(desired, actual, v, a);
  EXPECT_LT((a - literal - desired.acceleration).norm(), 1e-12);
  s.feedforward = false;
  ImpedanceLaw(s).commandedAcceleration(desired, actual, v, a);
  EXPECT_LT((a - literal).norm(), 1e-12);
  s.K(0, 0) = -1.0;
  EXPECT_THROW(ImpedanceLaw{s}, octane::Error);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> randomJacobian(std::mt19937& rng, int n) {
  std::normal_distribution<double> N(0.0, 1.0);
  return Eigen::Matrix<double, 6, Eigen::Dynamic>::NullaryExpr(6, n, [&] { return N(rng); });
}

TEST(WeightedIk, ExactTaskAccelerationAndNullSpaceTerm) {
  std::mt19937 rng(23);
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 10;
  WeightedIkSettings s;
  Matrix A = Matrix::NullaryExpr(n, n, [&] { return N(rng); });
  s.W = A * A.transpose() + Matrix::Identity(n, n);
  WeightedPseudoInverseIk ik(n, s);
  WeightedIkSettings s_off = s;
  s_off.null_space_damping = false;
  WeightedPseudoInverseIk ik_off(n, s_off);
  for (int trial = 0; trial < 20; ++trial) {
    const auto J = randomJacobian(rng, n);
    const Vector6 Jdqd = Vector6::NullaryExpr([&] { return N(rng); });
    const Vector6 a = Vector6::NullaryExpr([&] { return N(rng); });
    const Vector qdot = Vector::NullaryExpr(n, [&] { return N(rng); });
    Vector qdd(n), qdd_off(n);
    ik.accelerations(J, Jdqd, a, qdot, qdd);
    ik_off.accelerations(J, Jdqd, a, qdot, qdd_off);
    ASSERT_EQ(ik.damping(), 0.0);
    EXPECT_LT((J * qdd - (a - Jdqd)).norm(), 1e-10);
    EXPECT_LT((J * qdd_off - (a - Jdqd)).norm(), 1e-10);
    // The damping term k_N (I - J^+ J)(-qdot) lies in the null space of J ...
    const Vector dn = qdd - qdd_off;
    EXPECT_LT((J * dn).norm(), 1e-10);
    // ... and equals it computed with an explicit projector (test-only inverse).
    const Matrix Winv = s.W.inverse();
    const Matrix Jp = Winv * J.transpose() * (J * Winv * J.transpose()).inverse();
    const Vector expected = 5.0 * (Matrix::Identity(n, n) - Jp * J) * (-qdot);
    EXPECT_LT((dn - expected).norm(), 1e-10);
    // W-weighted minimum norm: qdd_off solves min 1/2 x^T W x s.t. J x = a - Jdqd.
    Matrix K = Matrix::Zero(n + 6, n + 6);
    K.topLeftCorner(n, n) = s.W;
    K.topRightCorner(n, 6) = J.transpose();
    K.bottomLeftCorner(6, n) = J;
    Vector rhs = Vector::Zero(n + 6);
    rhs.tail(6) = a - Jdqd;
    const Vector x_ref = Eigen::FullPivLU<Matrix>(K).solve(rhs).head(n);
    EXPECT_LT((qdd_off - x_ref).norm(), 1e-10);
    // Velocity level (eq 21): J qdot = xdot.
    Vector qd(n);
    ik.velocities(J, a, qd);
    EXPECT_LT((J * qd - a).norm(), 1e-10);
  }
}

TEST(WeightedIk, DampingRisesNearASingularJacobian) {
  std::mt19937 rng(24);
  const int n = 10;
  WeightedPseudoInverseIk ik(n);
  auto J = randomJacobian(rng, n);
  const Vector6 zero = Vector6::Zero();
  const Vector6 a = Vector6::Ones();
  const Vector qdot = Vector::Zero(n);
  Vector qdd(n);
  double last_damping = -1.0;
  // Row 5 approaches row 4: sigma_min -> 0 and lambda rises to max_damping.
  const Eigen::Matrix<double, 1, Eigen::Dynamic> r4 = J.row(4);
  const Eigen::Matrix<double, 1, Eigen::Dynamic> r5 = J.row(5);
  for (double gap : {1.0, 1e-2, 1e-3, 1e-5, 0.0}) {
    J.row(5) = r4 + gap * (r5 - r4);
    ik.accelerations(J, zero, a, qdot, qdd);
    EXPECT_TRUE(qdd.allFinite());
    if (gap == 1.0) {
      EXPECT_EQ(ik.damping(), 0.0);
    } else {
      EXPECT_GT(ik.damping(), last_damping) << "gap " << gap;
      EXPECT_LT(ik.smallestSingularValue(), ik.settings().singular_threshold);
    }
    last_damping = ik.damping();
  }
  EXPECT_NEAR(ik.damping(), ik.settings().max_damping, 1e-6);
  EXPECT_LT(qdd.norm(), 1e3);  // bounded at the singularity
}

TEST(WeightedIk, RejectsBadInputAndDoesNotAllocate) {
  WeightedIkSettings s;
  s.W = -Matrix::Identity(10, 10);
  EXPECT_THROW(WeightedPseudoInverseIk(10, s), octane::Error);
  s.W = Matrix::Identity(9, 9);
  EXPECT_THROW(WeightedPseudoInverseIk(10, s), octane::Error);
  WeightedPseudoInverseIk ik(10);
  std::mt19937 rng(25);
  const auto J = randomJacobian(rng, 10);
  const auto J_bad = randomJacobian(rng, 9);
  const Vector6 v = Vector6::Ones();
  Vector qdot = Vector::Ones(10);
  Vector qdd(10);
  EXPECT_THROW(ik.accelerations(J_bad, v, v, qdot, qdd), octane::Error);

  const ImpedanceLaw law;
  RigidMotion load, desired;
  load.pose.p = Vector3(0.0, 0.0, 1.2);
  load.velocity << 0.1, -0.2, 0.3, 0.4, 0.5, -0.6;
  load.acceleration << 0.2, 0.1, -0.3, -0.1, 0.2, 0.3;
  Transform<double> grasp;
  grasp.R = rotationExp(Vector3(-0.3, 0.2, 1.4));
  grasp.p = Vector3(0.0, 0.5, 0.0);
  Vector6 a;
  Transform<double> actual;
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 5; ++k) {
    load.pose.R = rotationExp(Vector3(0.0, 0.0, 0.1 * k));
    attachedMotion(load, grasp, desired);
    law.commandedAcceleration(desired, actual, v, a);
    ik.accelerations(J, v, a, qdot, qdd);
    ik.velocities(J, v, qdot);
  }
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
