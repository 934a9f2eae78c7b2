// The paper's load reference and grasp frames (experiments/rover/load_reference.hpp), and stage 1's
// impedance law tracking it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "octane/core/error.hpp"
#include "octane/experiments/rover/load_reference.hpp"
#include "octane/formulations/stage1/impedance.hpp"
#include "octane/models/multibody/spatial.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace {

using namespace octane::formulations;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;
using octane::experiments::Arm;
using octane::experiments::LoadReference;
using octane::experiments::LoadReferenceSettings;
using octane::experiments::paperGrasp;
using octane::models::multibody::attachedMotion;
using octane::models::multibody::rotationExp;
using octane::models::multibody::rotationLog;
using octane::models::multibody::Transform;

constexpr double kPi = 3.14159265358979323846;

Vector3 vee(const Matrix3& S) {
  return Vector3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) / 2.0;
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
    const Transform<double> grasp = paperGrasp(arm);
    const auto eval = [&](double t, RigidMotion& m) {
      RigidMotion load;
      ref.evaluate(t, load);
      attachedMotion(load, grasp, m);
    };
    for (double t : {0.5, 2.5, 6.0}) expectMotionMatchesDifferences(eval, t, 1e-8);
  }
  // Grasp geometry: G_L at (0, -0.5, 0), a proper rotation; G_R its half turn about z.
  const Transform<double> gl = paperGrasp(Arm::Left);
  const Transform<double> gr = paperGrasp(Arm::Right);
  EXPECT_LT((gl.p - Vector3(0, -0.5, 0)).norm(), 1e-15);
  EXPECT_LT((gr.p - Vector3(0, 0.5, 0)).norm(), 1e-15);
  EXPECT_NEAR(gl.R.determinant(), 1.0, 1e-14);
  EXPECT_LT((gl.R.transpose() * gl.R - Matrix3::Identity()).norm(), 1e-14);
  const Matrix3 half_turn = Eigen::AngleAxisd(kPi, Vector3::UnitZ()).toRotationMatrix();
  EXPECT_LT((gr.R - half_turn * gl.R).norm(), 1e-14);
}

// The end-effector as a free rigid body driven by a_cmd, tracking an attachment point of the load
// reference: with feed-forward it tracks, the literal eq 18 lags.
double trackingError(bool feedforward) {
  ImpedanceSettings s;
  s.feedforward = feedforward;
  const ImpedanceLaw law(s);
  const LoadReference ref;
  const Transform<double> grasp = paperGrasp(Arm::Left);
  RigidMotion load, desired;
  ref.evaluate(0.0, load);
  attachedMotion(load, grasp, desired);
  Transform<double> pose = desired.pose;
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
    pose.R = rotationExp<double>(dt * vel.head<3>()) * pose.R;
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

// The reference and the attachment points are evaluated in every control step: no allocation.
TEST(LoadReference, EvaluateAndAttachedMotionDoNotAllocate) {
  const LoadReference ref;
  const Transform<double> grasp = paperGrasp(Arm::Right);
  RigidMotion load, desired;
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 5; ++k) {
    ref.evaluate(0.1 * k, load);
    attachedMotion(load, grasp, desired);
  }
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
