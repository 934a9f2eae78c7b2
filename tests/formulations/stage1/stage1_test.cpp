#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "octane/core/error.hpp"
#include "octane/formulations/stage1/impedance.hpp"
#include "octane/formulations/stage1/load_reference.hpp"
#include "octane/formulations/stage1/se3.hpp"
#include "octane/formulations/stage1/weighted_ik.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace {

using namespace octane::formulations;
using octane::Matrix;
using octane::Vector;

constexpr double kPi = 3.14159265358979323846;

Vector3 vee(const Matrix3& S) {
  return Vector3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) / 2.0;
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
  EXPECT_LT(rotationLog(Matrix3::Identity()).norm(), 1e-300);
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

// Central differences of the pose of a motion at t.
template <class Eval>
void expectMotionMatchesDifferences(const Eval& eval, double t, double tol) {
  const double h = 1e-5;
  RigidMotion m0, mp, mm;
  eval(t, m0);
  eval(t + h, mp);
  eval(t - h, mm);
  const Vector3 v_fd = (mp.pose.p - mm.pose.p) / (2 * h);
  const Vector3 w_fd = vee((mp.pose.R - mm.pose.R) / (2 * h) * m0.pose.R.transpose());
  const Vector6 acc_fd = (mp.velocity - mm.velocity) / (2 * h);
  EXPECT_LT((m0.velocity.tail<3>() - v_fd).norm(), tol) << "t = " << t;
  EXPECT_LT((m0.velocity.head<3>() - w_fd).norm(), tol) << "t = " << t;
  EXPECT_LT((m0.acceleration - acc_fd).norm(), tol) << "t = " << t;
}

TEST(LoadReference, PoseTwistAndAccelerationMatchFiniteDifferences) {
  const LoadReference ref;
  const auto eval = [&](double t, RigidMotion& m) { ref.evaluate(t, m); };
  for (double t : {0.3, 1.7, 4.0, 5.5, 7.9}) expectMotionMatchesDifferences(eval, t, 1e-8);
  RigidMotion m;
  ref.evaluate(0.0, m);
  EXPECT_LT((m.pose.p - Vector3(0, 0, 1.2)).norm(), 1e-15);
  EXPECT_LT((m.pose.R - Matrix3::Identity()).norm(), 1e-15);
  ref.evaluate(9.0, m);  // holding
  EXPECT_LT((m.pose.p - Vector3(1.0, 0.5, 1.4)).norm(), 1e-15);
  const Matrix3 R_end = (Eigen::AngleAxisd(20 * kPi / 180, Vector3::UnitZ()) *
                         Eigen::AngleAxisd(5 * kPi / 180, Vector3::UnitX()))
                            .toRotationMatrix();
  EXPECT_LT((m.pose.R - R_end).norm(), 1e-15);
  EXPECT_EQ(m.velocity.norm(), 0.0);
  EXPECT_EQ(m.acceleration.norm(), 0.0);
  EXPECT_DOUBLE_EQ(ref.duration(), 10.0);
  // Peak linear speed of the quintic: 15/8 |d| / T.
  ref.evaluate(4.0, m);
  EXPECT_NEAR(m.velocity.tail<3>().norm(), 15.0 / 8.0 * Vector3(1.0, 0.5, 0.2).norm() / 8.0, 1e-12);
  EXPECT_THROW(ref.evaluate(std::nan(""), m), octane::Error);
  LoadReferenceSettings bad;
  bad.move_duration = 0.0;
  EXPECT_THROW(LoadReference{bad}, octane::Error);
}

TEST(LoadReference, AttachmentPointsMatchFiniteDifferences) {
  const LoadReference ref;
  for (Arm arm : {Arm::Left, Arm::Right}) {
    const Pose grasp = paperGrasp(arm);
    const auto eval = [&](double t, RigidMotion& m) {
      RigidMotion load;
      ref.evaluate(t, load);
      attachedMotion(load, grasp, m);
    };
    for (double t : {0.5, 2.5, 6.0}) expectMotionMatchesDifferences(eval, t, 1e-8);
  }
  // Grasp geometry: G_L at (0, -0.5, 0), a proper rotation; G_R its half turn about z.
  const Pose gl = paperGrasp(Arm::Left);
  const Pose gr = paperGrasp(Arm::Right);
  EXPECT_LT((gl.p - Vector3(0, -0.5, 0)).norm(), 1e-15);
  EXPECT_LT((gr.p - Vector3(0, 0.5, 0)).norm(), 1e-15);
  EXPECT_NEAR(gl.R.determinant(), 1.0, 1e-14);
  EXPECT_LT((gl.R.transpose() * gl.R - Matrix3::Identity()).norm(), 1e-14);
  const Matrix3 half_turn = Eigen::AngleAxisd(kPi, Vector3::UnitZ()).toRotationMatrix();
  EXPECT_LT((gr.R - half_turn * gl.R).norm(), 1e-14);
}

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
  Pose actual;
  actual.R = rotationExp(Vector3(0.12, -0.18, 0.33));
  actual.p = Vector3(1.01, 1.98, 3.02);
  const Vector6 v = Vector6::NullaryExpr([&] { return N(rng); });
  Vector6 e;
  e.head<3>() = rotationLog(desired.pose.R * actual.R.transpose());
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

// The end-effector as a free rigid body driven by a_cmd, tracking an attachment point of the load
// reference: with feed-forward it tracks, the literal eq 18 lags.
double trackingError(bool feedforward) {
  ImpedanceSettings s;
  s.feedforward = feedforward;
  const ImpedanceLaw law(s);
  const LoadReference ref;
  const Pose grasp = paperGrasp(Arm::Left);
  RigidMotion load, desired;
  ref.evaluate(0.0, load);
  attachedMotion(load, grasp, desired);
  Pose pose = desired.pose;
  Vector6 vel = desired.velocity;
  const double dt = 1e-3;
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * dt;
    ref.evaluate(t, load);
    attachedMotion(load, grasp, desired);
    Vector6 a;
    law.commandedAcceleration(desired, pose, vel, a);
    Vector6 err;
    ImpedanceLaw::poseError(desired.pose, pose, err);
    worst = std::max(worst, err.norm());
    // Semi-implicit Euler on SE(3): velocity first, then the pose with the new velocity.
    vel += dt * a;
    pose.R = rotationExp(dt * vel.head<3>()) * pose.R;
    pose.p += dt * vel.tail<3>();
  }
  return worst;
}

TEST(Impedance, FeedForwardTracksTheLoadReferenceAndTheLiteralLawLags) {
  const double with_ff = trackingError(true);
  const double literal = trackingError(false);
  EXPECT_LT(with_ff, 2e-3);
  EXPECT_GT(literal, 5.0 * with_ff);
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
  const LoadReference ref;
  const Pose grasp = paperGrasp(Arm::Right);
  RigidMotion load, desired;
  Vector6 a;
  Pose actual;
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 5; ++k) {
    ref.evaluate(0.1 * k, load);
    attachedMotion(load, grasp, desired);
    law.commandedAcceleration(desired, actual, v, a);
    ik.accelerations(J, v, a, qdot, qdd);
    ik.velocities(J, v, qdot);
  }
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
