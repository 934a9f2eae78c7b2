// The closed-chain rover system: nominal configuration (docs/system.md's printed numbers), the KKT
// solve (load Newton-Euler, robot equations, inverse dynamics), free runs (constraint drift,
// energy), derivatives (finite differences; autodiff against double), no allocation, bad input.

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;
using octane::Vector;

namespace {

const ox::RoverSystem& paperSystem() {
  static const ox::RoverSystem system;
  return system;
}

// Velocity of the loop-closure residual is linear in qdot: its matrix, column by column.
Eigen::Matrix<double, 6, 20> velocityConstraintMatrix(const ox::RoverSystem& sys, const Vector& y,
                                                      ox::RoverSystemData& d) {
  Eigen::Matrix<double, 6, 20> C;
  Vector e(6), pos(6), acc(6);
  const Vector qdd = Vector::Zero(20);
  for (int k = 0; k < 20; ++k) {
    Vector yk = y;
    yk.tail(20).setZero();
    yk(20 + k) = 1.0;
    sys.constraintResiduals(yk, qdd, d, pos, e, acc);
    C.col(k) = e;
  }
  return C;
}

// A state on the constraint manifold: nominal pose, random velocity projected onto the
// constraint's null space.
Vector consistentState(const ox::RoverSystem& sys, ox::RoverSystemData& d, double speed,
                       unsigned seed) {
  Vector y = sys.nominalState();
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, speed);
  Vector v(20);
  for (int k = 0; k < 20; ++k) v(k) = n(rng);
  const Eigen::Matrix<double, 6, 20> C = velocityConstraintMatrix(sys, y, d);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(C, Eigen::ComputeFullV);
  const Eigen::MatrixXd N = svd.matrixV().rightCols(14);
  y.tail(20) = N * (N.transpose() * v);
  return y;
}

// Classical RK4 on y' = f(y) with an extra scalar integrand (the power of the inputs).
struct Rk4Run {
  double max_pos = 0, max_vel = 0, max_acc = 0;
};

Rk4Run integrate(const ox::RoverSystem& sys, Vector& y, const Vector& u, double T, double h,
                 double* work) {
  auto ws = sys.makeData();
  auto& d = *ws;
  Rk4Run run;
  Vector pos(6), vel(6), acc(6);
  auto rhs = [&](const Vector& yy, Vector& f, double& power) {
    sys.calc(yy, u, d);
    f = d.f;
    Eigen::Matrix<double, 20, 1> gen;
    for (int i = 0; i < 2; ++i) {
      const double psi = yy(ox::RoverSystem::roverPose(i, 2));
      gen(ox::RoverSystem::roverPose(i, 0)) =
          std::cos(psi) * u(ox::RoverSystem::roverWrench(i, 0)) -
          std::sin(psi) * u(ox::RoverSystem::roverWrench(i, 1));
      gen(ox::RoverSystem::roverPose(i, 1)) =
          std::sin(psi) * u(ox::RoverSystem::roverWrench(i, 0)) +
          std::cos(psi) * u(ox::RoverSystem::roverWrench(i, 1));
      gen.segment<8>(ox::RoverSystem::roverPose(i, 2)) =
          u.segment<8>(ox::RoverSystem::roverWrench(i, 2));
    }
    power = gen.dot(yy.tail(20));
  };
  const int steps = static_cast<int>(std::lround(T / h));
  Vector k1(40), k2(40), k3(40), k4(40);
  double p1, p2, p3, p4;
  for (int s = 0; s < steps; ++s) {
    rhs(y, k1, p1);
    rhs(y + 0.5 * h * k1, k2, p2);
    rhs(y + 0.5 * h * k2, k3, p3);
    rhs(y + h * k3, k4, p4);
    y += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (work) *work += h / 6.0 * (p1 + 2 * p2 + 2 * p3 + p4);
    if (s % 4 != 3) continue;  // residuals every fourth step keep the test fast
    sys.calc(y, u, d);
    const Vector qdd = d.f.tail(20);
    sys.constraintResiduals(y, qdd, d, pos, vel, acc);
    run.max_pos = std::max(run.max_pos, pos.cwiseAbs().maxCoeff());
    run.max_vel = std::max(run.max_vel, vel.cwiseAbs().maxCoeff());
    run.max_acc = std::max(run.max_acc, acc.cwiseAbs().maxCoeff());
  }
  return run;
}

// Inputs that hold the nominal pose: half the load's weight on each grasp, no internal wrench.
Vector holdingInput(const ox::RoverSystem& sys, ox::RoverSystemData& d, const Vector& y) {
  sys.computeTerms(y, d);
  const double w = sys.parameters().load_mass * sys.parameters().gravity;
  Vector Q(12);
  // The minimum-norm split: equal upward forces, no moments (the grasps' moments about the CoM
  // cancel by symmetry).
  for (int i = 0; i < 2; ++i) {
    Q.segment<3>(6 * i).setZero();
    Q.segment<3>(6 * i + 3) = Eigen::Vector3d(0, 0, w / 2);
  }
  Vector u(20);
  sys.inverseDynamics(y, Vector::Zero(20), Q, d, u);
  return u;
}

TEST(RoverSystem, NominalConfigurationMatchesSystemMd) {
  const auto& sys = paperSystem();
  auto d = sys.makeData();
  const Vector& y = sys.nominalState();
  Vector pos(6), vel(6), acc(6);
  sys.constraintResiduals(y, Vector::Zero(20), *d, pos, vel, acc);
  EXPECT_LT(pos.norm(), 1e-11);
  // The load sits where docs/system.md puts it.
  EXPECT_LT((d->terms.load_pose.p - Eigen::Vector3d(0, 0, 1.2)).norm(), 1e-11);
  EXPECT_LT((d->terms.load_pose.R - Eigen::Matrix3d::Identity()).norm(), 1e-11);
  // The same angles serve both arms (the set-up is symmetric under a half turn).
  EXPECT_LT((y.segment<7>(3) - y.segment<7>(13)).norm(), 1e-9);
  const Eigen::Matrix<double, 6, 7> Ja = d->terms.arm[0].J.rightCols<7>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ja);
  const double smin = svd.singularValues()(5);
  EXPECT_NEAR(smin, 0.45, 0.01);
  EXPECT_NEAR(svd.singularValues()(0) / smin, 6.3, 0.1);
  // Holding torques, rounded to 1 N m in docs/system.md.
  Eigen::Matrix<double, 7, 1> own, with_load, expect_own, expect_load;
  expect_own << 0, 8, -151, -52, -6, 3, 0;
  expect_load << 0, 17, -225, -89, -18, 11, 0;
  own = d->terms.arm[0].c.tail<7>();
  const Vector u = holdingInput(sys, *d, y);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(
        (d->terms.arm[static_cast<std::size_t>(i)].c.tail<7>() - expect_own).cwiseAbs().maxCoeff(),
        0.5 + 1e-9);
    with_load = u.segment<7>(ox::RoverSystem::jointTorque(i, 0));
    EXPECT_LT((with_load - expect_load).cwiseAbs().maxCoeff(), 0.5 + 1e-9) << with_load.transpose();
  }
  // Held that way, the system stays at rest: the KKT solve returns zero accelerations and the
  // half-and-half contact wrenches.
  sys.forwardDynamics(y, u, *d);
  EXPECT_LT(d->terms.qdd.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(d->terms.Q(5), 0.5 * sys.parameters().load_mass * 9.81, 1e-8);
  EXPECT_NEAR(d->terms.Q(11), 0.5 * sys.parameters().load_mass * 9.81, 1e-8);
}

TEST(RoverSystem, KktSolutionSatisfiesLoadAndRobotEquations) {
  const auto& sys = paperSystem();
  auto d = sys.makeData();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-50, 50);
  double worst_load = 0, worst_robot = 0, worst_acc = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector y = consistentState(sys, *d, 0.5, 100 + trial);
    Vector u(20);
    for (int k = 0; k < 20; ++k) u(k) = U(rng);
    sys.forwardDynamics(y, u, *d);
    const Vector qdd = d->terms.qdd;
    const Vector Q = d->terms.Q;
    // Load Newton-Euler: the wrench the grasps apply equals Mt * acc + bt.
    Vector w(6);
    sys.loadWrench(y, qdd, *d, w);
    Eigen::Matrix<double, 6, 1> applied = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 2; ++i) {
      applied += d->terms.GammaT[static_cast<std::size_t>(i)].transpose() * Q.segment<6>(6 * i);
    }
    worst_load = std::max(worst_load, (applied - w).cwiseAbs().maxCoeff() / (1 + w.norm()));
    // Robot equations, through inverse dynamics: the same u comes back.
    Vector u_back(20);
    sys.inverseDynamics(y, qdd, Q, *d, u_back);
    worst_robot = std::max(worst_robot, (u_back - u).cwiseAbs().maxCoeff() / (1 + u.norm()));
    Vector pos(6), vel(6), acc(6);
    sys.constraintResiduals(y, qdd, *d, pos, vel, acc);
    worst_acc = std::max(worst_acc, acc.cwiseAbs().maxCoeff());
  }
  std::printf("load Newton-Euler %.2e, robot equations %.2e, acceleration residual %.2e\n",
              worst_load, worst_robot, worst_acc);
  EXPECT_LT(worst_load, 1e-10);
  EXPECT_LT(worst_robot, 1e-10);
  EXPECT_LT(worst_acc, 1e-9);
}

TEST(RoverSystem, FreeRunWithoutGravityKeepsConstraintsAndKineticEnergy) {
  ox::RoverSystemParameters p;
  p.gravity = 0.0;
  const ox::RoverSystem sys(p);
  auto d = sys.makeData();
  Vector y = consistentState(sys, *d, 0.3, 11);
  const double T0 = sys.kineticEnergy(y, *d);
  const Rk4Run run = integrate(sys, y, Vector::Zero(20), 10.0, 2.5e-4, nullptr);
  const double T1 = sys.kineticEnergy(y, *d);
  std::printf(
      "10 s free run: residuals pos %.2e vel %.2e acc %.2e; kinetic energy %.6e -> "
      "relative change %.2e\n",
      run.max_pos, run.max_vel, run.max_acc, T0, std::abs(T1 - T0) / T0);
  EXPECT_GT(T0, 0.1);
  EXPECT_LT(run.max_pos, 1e-8);
  EXPECT_LT(run.max_vel, 1e-8);
  EXPECT_LT(run.max_acc, 1e-8);
  EXPECT_LT(std::abs(T1 - T0) / T0, 1e-8);
}

TEST(RoverSystem, WorkEnergyBalanceWithGravity) {
  const auto& sys = paperSystem();
  auto d = sys.makeData();
  Vector y = consistentState(sys, *d, 0.02, 21);
  Vector u = holdingInput(sys, *d, y);
  // A net push, so work is done: rover wrenches of 20 N, and torques small enough for the light
  // wrist links (about 0.005 kg m^2 about their axes) to stay slow; the held pose is unstable, so
  // the run is short.
  for (int k = 0; k < 20; ++k) u(k) += (k % 10 < 3 ? 20.0 : 0.5) * std::sin(1.0 + k);
  const double E0 = sys.kineticEnergy(y, *d) + sys.potentialEnergy(y, *d);
  double work = 0.0;
  const Rk4Run run = integrate(sys, y, u, 0.5, 2.5e-4, &work);
  const double E1 = sys.kineticEnergy(y, *d) + sys.potentialEnergy(y, *d);
  const double scale = std::abs(work) + sys.kineticEnergy(y, *d);
  std::printf("work-energy: dE %.9e, input work %.9e, mismatch %.2e relative; drift pos %.2e\n",
              E1 - E0, work, std::abs(E1 - E0 - work) / scale, run.max_pos);
  EXPECT_GT(std::abs(work), 1.0);
  EXPECT_LT(std::abs(E1 - E0 - work) / scale, 1e-9);
  EXPECT_LT(run.max_pos, 1e-8);
}

TEST(RoverSystem, DerivativesAgreeWithFiniteDifferencesAndAutodiffWithDouble) {
  const auto& sys = paperSystem();
  auto d = sys.makeData();
  Vector y = consistentState(sys, *d, 0.5, 5);
  y.head(20) += 0.01 * Vector::LinSpaced(20, -1, 1);  // off the manifold: Baumgarte terms matter
  Vector u = holdingInput(sys, *d, sys.nominalState());
  u += Vector::LinSpaced(20, -3, 3);
  const octane::DerivativeCheck check = octane::checkDerivatives(sys, y, u, Vector());
  EXPECT_TRUE(check.passed) << check.worst << " max error " << check.max_error;
  std::printf("derivative check max error %.2e\n", check.max_error);
  sys.calcDiffByAutodiff(y, u, *d);  // fills d->ad, the whole-evaluation autodiff terms
  double worst = 0;
  for (int k = 0; k < 20; ++k) {
    worst = std::max(
        worst, std::abs(d->ad.qdd(k).value() - d->terms.qdd(k)) / (1 + std::abs(d->terms.qdd(k))));
  }
  for (int k = 0; k < 12; ++k) {
    worst = std::max(worst,
                     std::abs(d->ad.Q(k).value() - d->terms.Q(k)) / (1 + std::abs(d->terms.Q(k))));
  }
  std::printf("autodiff vs double value: %.2e\n", worst);
  // Same operations, but the double path is vectorised (different summation order); the KKT
  // solve amplifies that rounding by its condition number (~1e3), hence 1e-12 rather than eps.
  EXPECT_LT(worst, 1e-12);
}

TEST(RoverSystem, EvaluationDoesNotAllocate) {
  const auto& sys = paperSystem();
  auto d = sys.makeData();
  const Vector y = sys.nominalState();
  const Vector u = Vector::Constant(20, 1.0);
  sys.calcDiff(y, u, *d);
  octane::testing::AllocationCounter count;
  sys.computeTerms(y, *d);
  sys.calc(y, u, *d);
  sys.forwardDynamics(y, u, *d);
  sys.calcDiff(y, u, *d);
  EXPECT_EQ(count.allocations(), 0);
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
}

TEST(RoverSystem, BadInputGivesClearErrors) {
  const auto& sys = paperSystem();
  auto d = sys.makeData();
  const Vector y = sys.nominalState();
  const Vector u = Vector::Zero(20);
  EXPECT_THROW(sys.calc(Vector::Zero(39), u, *d), octane::Error);
  EXPECT_THROW(sys.calc(y, Vector::Zero(21), *d), octane::Error);
  Vector bad = y;
  bad(7) = std::nan("");
  EXPECT_THROW(sys.calc(bad, u, *d), octane::Error);
  EXPECT_THROW(sys.forwardDynamics(bad, u, *d), octane::Error);
  Vector ubad = u;
  ubad(3) = INFINITY;
  EXPECT_THROW(sys.calcDiff(y, ubad, *d), octane::Error);
  // Config overrides: unknown key, negative mass.
  ox::RoverSystemParameters p;
  try {
    p.set("load.mas", 3.0);
    ADD_FAILURE() << "unknown key accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'load.mas'"), std::string::npos) << e.what();
  }
  p.set("load.mass", -1.0);
  try {
    p.validate();
    ADD_FAILURE() << "negative mass accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("load.mass"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ox::RoverSystem{p}, octane::Error);
  // An override that is valid changes the model.
  ox::RoverSystemParameters heavy;
  heavy.set("load.mass", 20.0);
  const ox::RoverSystem sys20(heavy);
  EXPECT_DOUBLE_EQ(sys20.loadInertia().m, 20.0);
  // An unreachable grasp (load far out of reach) is reported, not silently mis-solved.
  ox::RoverSystemParameters far;
  far.set("load.z", 6.0);
  EXPECT_THROW(ox::RoverSystem{far}, octane::Error);
}

// Two identical rover-arms on the same spot grasping the same point, both at the configuration
// of greatest end-effector height: there neither arm can move its grasp vertically, so a vertical
// force pair on the two grasps is invisible to both trees and the KKT system is singular.
TEST(RoverSystem, SingularGraspConfigurationIsReported) {
  ox::RoverSystemParameters p;
  p.grasp_R = p.grasp_L;
  p.rover_R_pose = p.rover_L_pose;
  const ox::RoverSystem sys(p);
  auto d = sys.makeData();
  Vector y = sys.nominalState();
  const ox::RoverArm& arm = sys.arm(0);
  mb::TreeData<double> td(arm.tree());
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 10);
  Eigen::Matrix<double, 10, 1> q = y.head<10>();
  for (int it = 0; it < 20000; ++it) {  // gradient ascent on the end-effector height
    mb::forwardKinematics<double>(arm.tree(), td, q);
    mb::frameJacobian<double>(arm.tree(), td, arm.endEffectorFrame(), J);
    const Eigen::Matrix<double, 7, 1> grad = J.row(5).tail<7>().transpose();
    if (grad.norm() < 1e-9) break;
    q.tail<7>() += 0.2 * grad;
  }
  ASSERT_LT(J.row(5).norm(), 1e-8);
  y.head<10>() = q;
  y.segment<10>(10) = q;
  y.tail(20).setZero();
  try {
    sys.forwardDynamics(y, Vector::Zero(20), *d);
    ADD_FAILURE() << "singular grasp accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("singular grasp"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sys.calc(y, Vector::Zero(20), *d), octane::Error);
  // Away from it (the nominal state of the same set-up) the solve goes through.
  EXPECT_NO_THROW(sys.forwardDynamics(sys.nominalState(), Vector::Zero(20), *d));
}

}  // namespace

// calcDiff (per-tree 20-direction autodiff pushed through the KKT factorisation) against the
// whole-evaluation 40-direction autodiff, on states on and off the constraint manifold, with and
// without gravity and Baumgarte terms.
TEST(RoverSystem, FastDerivativesEqualWholeEvaluationAutodiff) {
  ox::RoverSystemParameters no_gravity;
  no_gravity.gravity = 0.0;
  no_gravity.stabilisation_frequency = 0.0;
  const ox::RoverSystem other(no_gravity);
  double worst = 0;
  int cases = 0;
  for (const ox::RoverSystem* sys : {&paperSystem(), &other}) {
    auto fast = sys->makeData();
    auto ref = sys->makeData();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    for (unsigned seed = 1; seed <= 4; ++seed) {
      Vector y = consistentState(*sys, *fast, 0.3 * seed, seed);
      if (seed % 2 == 0) {
        for (int k = 0; k < 20; ++k) y(k) += 0.03 * uni(rng);  // off the manifold
      }
      Vector u = holdingInput(*sys, *fast, sys->nominalState());
      for (int k = 0; k < 20; ++k) u(k) += 20.0 * uni(rng);
      sys->calcDiff(y, u, *fast);
      sys->calcDiffByAutodiff(y, u, *ref);
      auto rel = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
        return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
      };
      const double e =
          std::max({rel(fast->f, ref->f), rel(fast->fx, ref->fx), rel(fast->fu, ref->fu),
                    rel(fast->dQ_dy, ref->dQ_dy), rel(fast->dQ_du, ref->dQ_du)});
      EXPECT_LT(e, 1e-10) << "seed " << seed << " gravity " << sys->parameters().gravity;
      // Not trivially equal: the state Jacobian has entries of both arms' states in each block.
      EXPECT_GT((fast->fx.block<20, 20>(20, 0).cwiseAbs().maxCoeff()), 1e-3);
      EXPECT_GT(fast->dQ_dy.cwiseAbs().maxCoeff(), 1e-3);
      worst = std::max(worst, e);
      ++cases;
    }
  }
  std::printf(
      "calcDiff vs whole-evaluation autodiff over %d states: max relative difference %.2e\n", cases,
      worst);
  // The reference path allocates nothing either.
  auto d = paperSystem().makeData();
  const Vector y = paperSystem().nominalState();
  const Vector u = Vector::Constant(20, 1.0);
  paperSystem().calcDiffByAutodiff(y, u, *d);
  octane::testing::AllocationCounter count;
  paperSystem().calcDiffByAutodiff(y, u, *d);
  EXPECT_EQ(count.allocations(), 0);
}

// calcDiff's per-tree pass runs RNEA in ArmAutoDiff, which takes shortcuts for joints on a
// coordinate axis and for constant placements. On a branched tree that also has joints off the
// axes: poses against their definition, RNEA against CRBA + bias forces, and the autodiff pass
// against the double one (values) and central differences (derivatives).
TEST(RoverSystem, TreeAutodiffRneaOnGeneralJoints) {
  mb::KinematicTree tree;
  const Eigen::Vector3d skew_axis = Eigen::Vector3d(1, 2, -1).normalized();
  const Eigen::Vector3d skew_axis2 = Eigen::Vector3d(-0.3, 0.4, 1).normalized();
  auto placement = [](double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& p) {
    mb::Transform<double> X;
    X.R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    X.p = p;
    return X;
  };
  auto inertia = [](double m, double c) {
    return mb::Inertia<double>::fromCom(m, Eigen::Vector3d(c, -0.5 * c, 0.2),
                                        Eigen::Vector3d(0.3, 0.2, 0.4).asDiagonal());
  };
  using J = mb::JointType;
  tree.addBody({"slide x", -1, placement(0.3, {0, 0, 1}, {0.1, 0, 0}), J::kPrismatic,
                Eigen::Vector3d::UnitX(), mb::Inertia<double>()});
  tree.addBody({"hinge skew", 0, placement(0.7, {1, 1, 0}, {0, 0.2, 0.5}), J::kRevolute, skew_axis,
                inertia(2.0, 0.3)});
  tree.addBody({"slide skew", 1, placement(-0.4, {0, 1, 1}, {0.3, 0, 0}), J::kPrismatic, skew_axis2,
                inertia(1.0, 0.1)});
  tree.addBody({"hinge y", 1, placement(1.1, {1, 0, 0}, {0, -0.4, 0.1}), J::kRevolute,
                Eigen::Vector3d::UnitY(), inertia(1.5, -0.2)});
  tree.addBody({"hinge z", 2, placement(0.2, {0, 1, 0}, {0.5, 0.1, 0}), J::kRevolute,
                Eigen::Vector3d::UnitZ(), inertia(0.8, 0.4)});
  tree.addBody({"slide z", 4, placement(-0.9, {1, 0, 1}, {0, 0, 0.3}), J::kPrismatic,
                Eigen::Vector3d::UnitZ(), inertia(0.5, 0.2)});
  const int n = tree.nq();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  Eigen::VectorXd q(n), v(n), a(n);
  for (int k = 0; k < n; ++k) {
    q(k) = U(rng);
    v(k) = U(rng);
    a(k) = U(rng);
  }
  mb::TreeData<double> td(tree), all(tree);
  mb::rnea<double>(tree, td, q, v, a);
  mb::computeAllTerms<double>(tree, all, q, v);
  EXPECT_LT((td.tau - (all.M * a + all.tau)).norm(), 1e-11 * (1 + td.tau.norm()));
  for (int k = 0; k < n; ++k) {
    const mb::Body& b = tree.bodies()[static_cast<std::size_t>(k)];
    mb::Transform<double> joint;
    if (b.joint == J::kRevolute) {
      joint.R = Eigen::AngleAxisd(q(k), b.axis).toRotationMatrix();
    } else {
      joint.p = b.axis * q(k);
    }
    const mb::Transform<double> parent =
        b.parent < 0 ? mb::Transform<double>() : td.oMi[static_cast<std::size_t>(b.parent)];
    const mb::Transform<double> expected = parent * b.placement * joint;
    const auto& X = td.oMi[static_cast<std::size_t>(k)];
    EXPECT_LT((X.R - expected.R).norm() + (X.p - expected.p).norm(), 1e-12) << "body " << k;
  }
  // Autodiff: directions 0..n-1 are q, n..2n-1 are v.
  using AD = ox::ArmAutoDiff;
  mb::TreeData<AD> ad(tree);
  mb::VecX<AD> q_ad(n), v_ad(n), a_ad(n);
  for (int k = 0; k < n; ++k) {
    q_ad(k) = AD(q(k), AD::DerType::Unit(k));
    v_ad(k) = AD(v(k), AD::DerType::Unit(n + k));
    a_ad(k) = AD(a(k));
  }
  mb::rnea<AD>(tree, ad, q_ad, v_ad, a_ad);
  const double h = 1e-6;
  double worst_value = 0, worst_derivative = 0;
  for (int k = 0; k < n; ++k) {
    worst_value = std::max(worst_value, std::abs(ad.tau(k).value() - td.tau(k)));
    const auto& R = ad.oMi[static_cast<std::size_t>(k)].R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        worst_value = std::max(
            worst_value, std::abs(R(r, c).value() - td.oMi[static_cast<std::size_t>(k)].R(r, c)));
      }
    }
  }
  mb::TreeData<double> tp(tree), tm(tree);
  for (int dir = 0; dir < 2 * n; ++dir) {
    Eigen::VectorXd qp = q, qm = q, vp = v, vm = v;
    if (dir < n) {
      qp(dir) += h;
      qm(dir) -= h;
    } else {
      vp(dir - n) += h;
      vm(dir - n) -= h;
    }
    mb::rnea<double>(tree, tp, qp, vp, a);
    mb::rnea<double>(tree, tm, qm, vm, a);
    for (int k = 0; k < n; ++k) {
      const double fd = (tp.tau(k) - tm.tau(k)) / (2 * h);
      worst_derivative = std::max(worst_derivative,
                                  std::abs(ad.tau(k).derivatives()(dir) - fd) / (1 + std::abs(fd)));
    }
  }
  EXPECT_LT(worst_value, 1e-12);
  EXPECT_LT(worst_derivative, 1e-7);
  std::printf("general joints: autodiff RNEA value %.1e, derivative vs central differences %.1e\n",
              worst_value, worst_derivative);
}
