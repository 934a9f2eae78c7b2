// Internal consistency of the tree algorithms and their autodiff instantiation: RNEA against
// CRBA, Jdot*qdot and frame velocity against differences of the Jacobian, the fused pass against
// the separate ones, autodiff derivatives against the analytic Jacobian, and no allocation.

#include <gtest/gtest.h>

#include <random>

#include "octane/core/error.hpp"
#include "octane/core/autodiff.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace mb = octane::models::multibody;
// The library's autodiff scalar: q and v of one rover-arm are its 20 directions.
using Ad = octane::AutoDiffScalarN<mb::kTreeAutoDiffChunk>;
namespace ox = octane::experiments;

namespace {

struct Arm {
  ox::RoverSystemParameters p;
  ox::RoverArm arm{p, "L"};
  const mb::KinematicTree& tree = arm.tree();
  int ee = arm.endEffectorFrame();
};

Eigen::VectorXd randomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> U(-scale, scale);
  Eigen::VectorXd x(10);
  for (int k = 0; k < 10; ++k) x(k) = U(rng);
  return x;
}

TEST(TreeAlgorithms, RneaCrbaJacobianConsistency) {
  Arm a;
  mb::TreeData<double> td(a.tree), td2(a.tree);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = randomVector(rng, 3), v = randomVector(rng, 2),
                          acc = randomVector(rng, 2);
    mb::rnea<double>(a.tree, td, q, v, acc);
    const Eigen::VectorXd tau = td.tau;
    mb::computeAllTerms<double>(a.tree, td2, q, v);
    EXPECT_LT((tau - (td2.M * acc + td2.tau)).norm(), 1e-10 * (1 + tau.norm()));
    EXPECT_LT((td2.M - td2.M.transpose()).norm(), 1e-12);
    mb::crba<double>(a.tree, td, q);
    EXPECT_LT((td.M - td2.M).norm(), 1e-12);
    // Frame velocity is J v; Jdot v is the derivative of J v along the motion.
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 10), Jp(6, 10), Jm(6, 10);
    mb::frameJacobian<double>(a.tree, td2, a.ee, J);
    EXPECT_LT((J * v - mb::frameVelocity<double>(a.tree, td2, a.ee)).norm(), 1e-12);
    const mb::Vec6<double> jdot = mb::frameJdotQdot<double>(a.tree, td2, a.ee);
    const double h = 1e-6;
    mb::forwardKinematics<double>(a.tree, td, Eigen::VectorXd(q + h * v));
    mb::frameJacobian<double>(a.tree, td, a.ee, Jp);
    mb::forwardKinematics<double>(a.tree, td, Eigen::VectorXd(q - h * v));
    mb::frameJacobian<double>(a.tree, td, a.ee, Jm);
    EXPECT_LT((jdot - (Jp - Jm) * v / (2 * h)).norm(), 1e-7 * (1 + jdot.norm()));
  }
}

TEST(TreeAlgorithms, AutodiffMatchesDoubleAndAnalyticJacobian) {
  Arm a;
  mb::TreeData<double> td(a.tree);
  mb::TreeData<Ad> ad(a.tree);
  std::mt19937 rng(6);
  const Eigen::VectorXd q = randomVector(rng, 3), v = randomVector(rng, 2);
  mb::VecX<Ad> q_ad(10), v_ad(10);
  for (int k = 0; k < 10; ++k) {
    q_ad(k) = Ad(q(k), mb::kTreeAutoDiffChunk, k);
    v_ad(k) = Ad(v(k), mb::kTreeAutoDiffChunk, 10 + k);
  }
  mb::computeAllTerms<double>(a.tree, td, q, v);
  mb::computeAllTerms<Ad>(a.tree, ad, q_ad, v_ad);
  double worst = 0;
  for (int i = 0; i < 10; ++i) {
    worst = std::max(worst, std::abs(ad.tau(i).value() - td.tau(i)) / (1 + std::abs(td.tau(i))));
    for (int j = 0; j < 10; ++j) {
      worst =
          std::max(worst, std::abs(ad.M(i, j).value() - td.M(i, j)) / (1 + std::abs(td.M(i, j))));
    }
  }
  EXPECT_LT(worst, 1e-14);
  // d(position of the end effector)/dq from autodiff equals the linear rows of the Jacobian.
  const mb::Transform<Ad> X = mb::framePose<Ad>(a.tree, ad, a.ee);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 10);
  mb::frameJacobian<double>(a.tree, td, a.ee, J);
  for (int r = 0; r < 3; ++r) {
    EXPECT_LT((X.p(r).derivatives().head<10>() - J.row(3 + r).transpose()).norm(), 1e-12);
  }
  // d(bias force)/dv: c is quadratic in v, so 2 c(q, v) = dc/dv v + 2 g(q) ... check symmetry of
  // the velocity Hessian structure instead: dc/dv v = 2 (c(q, v) - c(q, 0)).
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(10);
  mb::TreeData<double> tg(a.tree);
  mb::rnea<double>(a.tree, tg, q, zero, zero);
  for (int i = 0; i < 10; ++i) {
    const double dcdv_v = ad.tau(i).derivatives().segment<10>(10).dot(v);
    EXPECT_NEAR(dcdv_v, 2 * (td.tau(i) - tg.tau(i)), 1e-10 * (1 + std::abs(td.tau(i))));
  }
}

TEST(TreeAlgorithms, NoAllocation) {
  Arm a;
  mb::TreeData<double> td(a.tree);
  mb::TreeData<Ad> ad(a.tree);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(10, 0.3),
                        v = Eigen::VectorXd::Constant(10, 0.2);
  mb::VecX<Ad> q_ad = q.cast<Ad>(), v_ad = v.cast<Ad>();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 10);
  octane::testing::AllocationCounter count;
  mb::computeAllTerms<double>(a.tree, td, q, v);
  mb::rnea<double>(a.tree, td, q, v, v);
  mb::crba<double>(a.tree, td, q);
  mb::forwardKinematics<double>(a.tree, td, q, v);
  mb::frameJacobian<double>(a.tree, td, a.ee, J);
  mb::computeAllTerms<Ad>(a.tree, ad, q_ad, v_ad);
  EXPECT_EQ(count.allocations(), 0);
}

TEST(TreeAlgorithms, BadTreesAreRejected) {
  mb::KinematicTree tree;
  mb::Body b;
  b.name = "b";
  b.parent = 3;
  EXPECT_THROW(tree.addBody(b), octane::Error);
  b.parent = -1;
  b.axis = Eigen::Vector3d(1, 1, 0);
  EXPECT_THROW(tree.addBody(b), octane::Error);
  b.axis = Eigen::Vector3d::UnitZ();
  b.inertia.m = -1.0;
  EXPECT_THROW(tree.addBody(b), octane::Error);
  b.inertia = mb::Inertia<double>::fromCom(1.0, Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d(1.0, 1.0, 5.0).asDiagonal());
  EXPECT_THROW(tree.addBody(b), octane::Error);  // violates the triangle inequality
  b.inertia =
      mb::Inertia<double>::fromCom(1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(tree.addBody(b), 0);
  EXPECT_THROW(tree.addFrame(mb::Frame{"f", 2, {}}), octane::Error);
  EXPECT_THROW(tree.frameIndex("nope"), octane::Error);
  EXPECT_THROW(
      mb::addDhChain(tree, 0, {}, {mb::DhRow{0.1, 0.2, 0.0}}, {mb::LinkBox{1, 1, 1, 1}}, "x"),
      octane::Error);
  EXPECT_THROW(mb::addDhChain(tree, 0, {}, {mb::DhRow{0.1, 0.0, 0.0}}, {}, "x"), octane::Error);
}

}  // namespace
