#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/stage1.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "octane/core/error.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/dense_qp_nlp.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
using octane::experiments::LeastSquaresAllocation;
using octane::experiments::LoadReference;
using octane::experiments::RoverAllocationController;
using octane::experiments::RoverAllocationEquations;
using octane::experiments::RoverAllocationSettings;
using octane::experiments::RoverAllocator;
using octane::experiments::RoverReference;
using octane::experiments::RoverStage1;
using octane::experiments::RoverStage1Output;
using octane::experiments::RoverSystem;
using octane::experiments::RoverSystemParameters;
using octane::experiments::StructuredOca;
using octane::experiments::Vector32;
using octane::formulations::BoxAllocation;
using octane::formulations::WeightedMinimumNormAllocation;

const RoverSystem& model() {
  static const RoverSystem m;
  return m;
}

// A model without Baumgarte terms: any qdd from its forward dynamics is consistent with the
// closed chain at the acceleration level, whatever the state.
const RoverSystem& unstabilisedModel() {
  static const RoverSystem m = [] {
    RoverSystemParameters p;
    p.stabilisation_frequency = 0.0;
    return RoverSystem(p);
  }();
  return m;
}

const RoverReference& reference() {
  static const RoverReference r(model());
  return r;
}

// A state near the reference at time t (q perturbed, velocity from the reference + noise).
Vector perturbedState(std::mt19937& rng, double t, double dq, double dv) {
  std::normal_distribution<double> N(0.0, 1.0);
  Vector y(40), u(20);
  reference().evaluate(t, y, u);
  for (int k = 0; k < 20; ++k) y(k) += dq * N(rng);
  for (int k = 20; k < 40; ++k) y(k) += dv * N(rng);
  return y;
}

double weightedCost(const Vector32& S, const octane::experiments::Matrix32& H) {
  return 0.5 * S.dot(H * S);
}

TEST(RoverReference, FollowsTheAttachmentPointsAndStaysOnTheClosedChain) {
  const RoverReference& ref = reference();
  EXPECT_LT(ref.worstPoseError(), 1e-9);
  auto d = model().makeData();
  Vector y(40), u(20), pos(6), vel(6), acc(6), qdd = Vector::Zero(20);
  for (double t : {0.0, 1.234, 4.0, 7.5, 9.0}) {
    ref.evaluate(t, y, u);
    model().constraintResiduals(y, qdd, *d, pos, vel, acc);
    EXPECT_LT(pos.cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
    EXPECT_LT(vel.cwiseAbs().maxCoeff(), 1e-6) << "t = " << t;
    EXPECT_EQ(u.cwiseAbs().maxCoeff(), 0.0);
  }
  // The interpolated velocity is the derivative of the interpolated position.
  Vector y1(40), y2(40);
  const double h = 1e-6;
  ref.evaluate(3.0 - h, y1, u);
  ref.evaluate(3.0 + h, y2, u);
  ref.evaluate(3.0, y, u);
  EXPECT_LT(((y2.head(20) - y1.head(20)) / (2 * h) - y.tail(20)).cwiseAbs().maxCoeff(), 1e-6);
  // Load pose at the end equals the reference's final pose.
  ref.evaluate(10.0, y, u);
  model().computeTerms(y, *d);
  octane::models::multibody::RigidMotion load;
  ref.load().evaluate(10.0, load);
  EXPECT_LT((d->terms.load_pose.p - load.pose.p).norm(), 1e-8);
  EXPECT_EQ(y.tail(20).cwiseAbs().maxCoeff(), 0.0);
}

TEST(RoverReference, RejectsBadSettingsAndTimes) {
  octane::experiments::RoverReferenceSettings s;
  s.step = 0.0;
  EXPECT_NE(octane::testing::messageOf([&] { RoverReference r(model(), s); }).find("step"),
            std::string::npos);
  s = {};
  s.clik_gain = -1.0;
  EXPECT_NE(octane::testing::messageOf([&] { RoverReference r(model(), s); }).find("clik_gain"),
            std::string::npos);
  Vector y(40), u(20);
  EXPECT_THROW(reference().evaluate(std::nan(""), y, u), octane::Error);
}

TEST(RoverAllocation, OcaSatisfiesTheEquationsAndNeverCostsMoreThanLs) {
  std::mt19937 rng(3);
  auto d = model().makeData();
  RoverStage1 stage1(model(), reference().load());
  RoverAllocationEquations eq(model());
  RoverAllocationSettings settings;
  StructuredOca oca(settings.weights.matrix());
  LeastSquaresAllocation ls;
  WeightedMinimumNormAllocation general(32, 26);
  RoverStage1Output out;
  for (int trial = 0; trial < 50; ++trial) {
    const double t = 0.2 * trial;
    const Vector y = perturbedState(rng, t, 0.01, 0.05);
    model().computeTerms(y, *d);
    stage1.compute(t, y, *d, out);
    eq.assemble(y, out.qdd, *d);
    oca.solve(eq);
    ls.solve(eq);
    const double scale = 1.0 + eq.e().cwiseAbs().maxCoeff();
    EXPECT_LT((eq.E() * oca.solution() - eq.e()).cwiseAbs().maxCoeff(), 1e-9 * scale);
    EXPECT_LT((eq.E() * ls.solution() - eq.e()).cwiseAbs().maxCoeff(), 1e-9 * scale);
    EXPECT_LE(weightedCost(oca.solution(), oca.H()),
              weightedCost(ls.solution(), oca.H()) * (1 + 1e-12));
    // The structured solve equals the general KKT solve of the 32 x 26 problem.
    ASSERT_EQ(general.solve(eq.E(), eq.e(), oca.H()),
              octane::formulations::AllocationStatus::Success);
    EXPECT_LT((general.solution() - oca.solution()).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + oca.solution().norm()));
  }
}

TEST(RoverAllocation, AssembleRefusesModelTermsThatWereNeverComputedOrAreOfAnotherState) {
  // Without the check, terms never computed gave NaN and terms of another state a wrong cost.
  std::mt19937 rng(11);
  auto d = model().makeData();
  RoverAllocationEquations eq(model());
  const Vector y = perturbedState(rng, 1.0, 0.01, 0.05);
  const Vector other = perturbedState(rng, 1.0, 0.01, 0.05);
  const Vector qdd = Vector::Zero(20);
  const std::string never = octane::testing::messageOf([&] { eq.assemble(y, qdd, *d); });
  EXPECT_NE(never.find("never computed"), std::string::npos) << never;
  EXPECT_NE(never.find("computeTerms(y, d)"), std::string::npos) << never;
  model().computeTerms(other, *d);
  const std::string stale = octane::testing::messageOf([&] { eq.assemble(y, qdd, *d); });
  EXPECT_NE(stale.find("another state"), std::string::npos) << stale;
  model().computeTerms(y, *d);
  EXPECT_NO_THROW(eq.assemble(y, qdd, *d));
  EXPECT_TRUE(eq.E().allFinite());
}

TEST(RoverAllocation, OcaEqualsIpoptOnTheSameProblem) {
  std::mt19937 rng(5);
  auto d = model().makeData();
  RoverStage1 stage1(model(), reference().load());
  RoverAllocationEquations eq(model());
  RoverAllocationSettings settings;
  settings.weights.joint = {1, 2, 0.5, 0.5, 3, 3, 3};
  settings.weights.contact_force = 4.0;
  StructuredOca oca(settings.weights.matrix());
  RoverStage1Output out;
  const Vector y = perturbedState(rng, 3.0, 0.01, 0.05);
  model().computeTerms(y, *d);
  stage1.compute(3.0, y, *d, out);
  eq.assemble(y, out.qdd, *d);
  oca.solve(eq);
  const Vector inf = Vector::Constant(32, std::numeric_limits<double>::infinity());
  octane::testing::DenseQpNlp nlp(oca.H(), Vector::Zero(32), eq.E(), eq.e(), -inf, inf);
  octane::solvers::IpoptSettings is;
  is.tolerance = 1e-12;
  is.constraint_tolerance = 1e-12;
  const octane::NlpResult r = octane::solvers::IpoptSolver(is).solve(nlp);
  ASSERT_EQ(r.status, octane::SolveStatus::Success) << r.solver_status;
  EXPECT_LT((r.x - oca.solution()).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + oca.solution().norm()));
}

TEST(RoverAllocation, DenseWeightsTakeTheGeneralPathAndAgree) {
  // A non-diagonal H couples the arms: the structured solve's dense path must still equal the
  // general 32 x 26 KKT solve; its diagonal path must equal the dense one for a diagonal H.
  std::mt19937 rng(19);
  std::normal_distribution<double> N(0.0, 1.0);
  octane::experiments::Matrix32 A =
      octane::experiments::Matrix32::NullaryExpr([&] { return N(rng); });
  const octane::experiments::Matrix32 H =
      A * A.transpose() / 32.0 + octane::experiments::Matrix32::Identity();
  auto d = model().makeData();
  RoverStage1 stage1(model(), reference().load());
  RoverAllocationEquations eq(model());
  RoverStage1Output out;
  const Vector y = perturbedState(rng, 6.0, 0.01, 0.05);
  model().computeTerms(y, *d);
  stage1.compute(6.0, y, *d, out);
  eq.assemble(y, out.qdd, *d);
  StructuredOca dense(H);
  dense.solve(eq);
  WeightedMinimumNormAllocation general(32, 26);
  ASSERT_EQ(general.solve(eq.E(), eq.e(), H), octane::formulations::AllocationStatus::Success);
  EXPECT_LT((general.solution() - dense.solution()).cwiseAbs().maxCoeff(),
            1e-9 * (1.0 + dense.solution().norm()));
  // The diagonal of H: the per-arm path, against the general solve as well.
  octane::experiments::Matrix32 Hd = octane::experiments::Matrix32(H.diagonal().asDiagonal());
  StructuredOca diagonal(Hd);
  diagonal.solve(eq);
  ASSERT_EQ(general.solve(eq.E(), eq.e(), Hd), octane::formulations::AllocationStatus::Success);
  EXPECT_LT((general.solution() - diagonal.solution()).cwiseAbs().maxCoeff(),
            1e-9 * (1.0 + diagonal.solution().norm()));
}

TEST(RoverAllocation, PredictedContactWrenchesEqualThePlantsForConsistentAccelerations) {
  // Accelerations from the plant itself are consistent with the closed chain: the u that OCA
  // allocates for them must reproduce them, and the plant's contact wrenches must equal OCA's Q.
  const RoverSystem& m = unstabilisedModel();
  const RoverReference ref(m);
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  auto d = m.makeData();
  RoverAllocationEquations eq(m);
  StructuredOca oca(RoverAllocationSettings{}.weights.matrix());
  Vector y(40), ur(20), u(20), u_oca(20);
  for (int trial = 0; trial < 20; ++trial) {
    ref.evaluate(0.5 * trial, y, ur);
    for (int k = 0; k < 20; ++k) y(k) += 0.01 * N(rng);
    for (int k = 20; k < 40; ++k) y(k) += 0.1 * N(rng);
    for (int k = 0; k < 20; ++k) u(k) = 50.0 * N(rng);
    m.forwardDynamics(y, u, *d);
    const Vector qdd = d->terms.qdd;
    m.computeTerms(y, *d);
    eq.assemble(y, qdd, *d);
    oca.solve(eq);
    RoverAllocationEquations::inputFromEffort(oca.solution(), u_oca);
    m.forwardDynamics(y, u_oca, *d);
    const double scale = 1.0 + d->terms.Q.cwiseAbs().maxCoeff();
    EXPECT_LT((d->terms.Q - oca.contactWrenches()).cwiseAbs().maxCoeff(), 1e-8 * scale);
    EXPECT_LT((d->terms.qdd - qdd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + qdd.cwiseAbs().maxCoeff()));
  }
}

TEST(RoverAllocation, LeastSquaresHasNoInternalWrench) {
  std::mt19937 rng(9);
  auto d = model().makeData();
  RoverStage1 stage1(model(), reference().load());
  RoverAllocationEquations eq(model());
  LeastSquaresAllocation ls;
  RoverStage1Output out;
  const Vector y = perturbedState(rng, 5.0, 0.01, 0.05);
  model().computeTerms(y, *d);
  stage1.compute(5.0, y, *d, out);
  eq.assemble(y, out.qdd, *d);
  ls.solve(eq);
  const auto& G = eq.graspMap();
  const Eigen::Matrix<double, 12, 12> P = G.transpose() * (G * G.transpose()).llt().solve(G);
  const Eigen::Matrix<double, 12, 1> Q = ls.contactWrenches();
  EXPECT_LT((Q - P * Q).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + Q.norm()));
  EXPECT_LT((G * Q - eq.loadWrench()).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + Q.norm()));
}

// Runs one controller at a few states of the reference.
template <typename F>
void atReferenceSamples(RoverAllocationController& c, F&& check) {
  std::mt19937 rng(11);
  Vector u(20);
  octane::ControllerStats stats;
  c.reset(0.0, model().nominalState());
  for (int k = 0; k < 20; ++k) {
    const double t = 0.5 * k;
    const Vector y = perturbedState(rng, t, 0.005, 0.02);
    c.computeInput(t, y, reference(), u, stats);
    check(u, stats);
  }
}

TEST(RoverAllocation, OcaBoxEqualsOcaWhenNoBoundIsActiveAndRespectsEveryBound) {
  RoverAllocationSettings oca_s, box_s;
  box_s.allocator = RoverAllocator::OcaBox;
  RoverAllocationController oca("oca", model(), reference().load(), oca_s);
  RoverAllocationController box("box", model(), reference().load(), box_s);
  Vector u_oca(20), u_box(20);
  octane::ControllerStats s1, s2;
  std::mt19937 rng(13);
  for (int k = 0; k < 10; ++k) {
    const double t = 0.9 * k;
    const Vector y = perturbedState(rng, t, 0.005, 0.02);
    oca.computeInput(t, y, reference(), u_oca, s1);
    box.computeInput(t, y, reference(), u_box, s2);
    EXPECT_EQ(s2.status, octane::SolveStatus::Success);
    EXPECT_LT((u_oca - u_box).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + u_oca.norm()));
  }
  // Limits on joints 3 and 4 just below what OCA commands at these samples: bounds become active.
  std::array<double, 7> peak{};
  atReferenceSamples(oca, [&](const Vector& u, const octane::ControllerStats&) {
    for (int i = 0; i < 2; ++i)
      for (std::size_t j = 0; j < 7; ++j)
        peak[j] = std::max(peak[j], std::abs(u(RoverSystem::jointTorque(i, static_cast<int>(j)))));
  });
  RoverAllocationSettings tight = box_s;
  tight.joint_torque_limit[2] = 0.95 * peak[2];
  tight.joint_torque_limit[3] = 0.95 * peak[3];
  RoverAllocationController limited("limited", model(), reference().load(), tight);
  int active = 0;
  atReferenceSamples(limited, [&](const Vector& u, const octane::ControllerStats& stats) {
    ASSERT_EQ(stats.status, octane::SolveStatus::Success);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 7; ++j) {
        EXPECT_LE(std::abs(u(RoverSystem::jointTorque(i, j))),
                  limited.settings().joint_torque_limit[static_cast<std::size_t>(j)] + 1e-7);
      }
    }
    Vector w(8);
    model().wheelTorques(u, w);
    EXPECT_LE(w.cwiseAbs().maxCoeff(), model().parameters().wheel_torque_limit + 1e-7);
    EXPECT_LT(stats.residual, 1e-8);
    active += limited.boxQpRan() && limited.boxQp().activeRowCount() > 0 ? 1 : 0;
  });
  EXPECT_GT(active, 0);
}

TEST(RoverAllocation, ReducedOcaBoxEqualsTheBoxAllocationOverTheExtendedEffort) {
  // The controller's 12-unknown QP with rows must give the S that BoxAllocation finds over S
  // extended by the 8 wheel torques (40 unknowns, 34 equations, bounds only).
  RoverAllocationSettings s;
  s.allocator = RoverAllocator::OcaBox;
  s.joint_torque_limit = {300, 300, 130, 12, 100, 100, 100};
  s.wheel_torque_limit = 1.5;
  RoverAllocationController c("box", model(), reference().load(), s);
  Eigen::Matrix<double, 4, 3> torque_map;
  Eigen::Vector4d column;
  for (int k = 0; k < 3; ++k) {
    model().arm(0).drive().wheelTorques(Eigen::Vector3d::Unit(k), column);
    torque_map.col(k) = column;
  }
  Matrix E = Matrix::Zero(34, 40);
  Vector e = Vector::Zero(34);
  Matrix H = Matrix::Zero(40, 40);
  H.topLeftCorner(32, 32) = s.weights.matrix();
  Vector lb = Vector::Constant(40, -std::numeric_limits<double>::infinity());
  Vector ub = -lb;
  for (int i = 0; i < 2; ++i) {
    E.block(26 + 4 * i, 32 + 4 * i, 4, 4).setIdentity();
    E.block(26 + 4 * i, 12 + 3 * i, 4, 3) = -torque_map;
    for (int j = 0; j < 7; ++j) {
      lb(18 + 7 * i + j) = -c.settings().joint_torque_limit[static_cast<std::size_t>(j)];
      ub(18 + 7 * i + j) = c.settings().joint_torque_limit[static_cast<std::size_t>(j)];
    }
    lb.segment(32 + 4 * i, 4).setConstant(-1.5);
    ub.segment(32 + 4 * i, 4).setConstant(1.5);
  }
  BoxAllocation reference_box(40, 34);
  int compared = 0;
  atReferenceSamples(c, [&](const Vector& u, const octane::ControllerStats& stats) {
    if (!c.boxQpRan() || stats.status != octane::SolveStatus::Success) return;
    E.topLeftCorner(26, 32) = c.equations().E();
    e.head(26) = c.equations().e();
    ASSERT_EQ(reference_box.solve(E, e, H, lb, ub),
              octane::formulations::AllocationStatus::Success);
    const Vector S_ref = reference_box.solution().head(32);
    EXPECT_LT((c.effort() - S_ref).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + S_ref.norm()));
    Vector u_ref(20);
    RoverAllocationEquations::inputFromEffort(S_ref, u_ref);
    EXPECT_LT((u - u_ref).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + u_ref.norm()));
    ++compared;
  });
  EXPECT_GE(compared, 8);  // the others are infeasible at these limits or need no QP
}

TEST(RoverAllocation, OcaBoxReportsLimitsNoAllocationCanMeetAndFallsBack) {
  RoverAllocationSettings s;
  s.allocator = RoverAllocator::OcaBox;
  s.joint_torque_limit = {1, 1, 1, 1, 1, 1, 1};  // cannot hold the load against gravity
  RoverAllocationController c("impossible", model(), reference().load(), s);
  atReferenceSamples(c, [&](const Vector& u, const octane::ControllerStats& stats) {
    EXPECT_EQ(stats.status, octane::SolveStatus::Fallback);
    EXPECT_EQ(c.boxQp().status(), octane::solvers::DenseQpStatus::Infeasible);
    EXPECT_NE(c.describeBox().find("infeasible"), std::string::npos) << c.describeBox();
    EXPECT_NE(c.describeBox().find("the limit of "), std::string::npos) << c.describeBox();
    EXPECT_TRUE(u.allFinite());
    EXPECT_LE(u.segment(3, 7).cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  });
}

TEST(RoverAllocation, ComputeInputDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  RoverAllocationSettings tight;
  tight.allocator = RoverAllocator::OcaBox;
  tight.joint_torque_limit = {300, 300, 130, 12, 100, 100, 100};  // active at these states
  for (RoverAllocator a :
       {RoverAllocator::LeastSquares, RoverAllocator::Oca, RoverAllocator::OcaBox}) {
    RoverAllocationSettings s = a == RoverAllocator::OcaBox ? tight : RoverAllocationSettings{};
    s.allocator = a;
    RoverAllocationController c("c", model(), reference().load(), s);
    std::mt19937 rng(17);
    const Vector y0 = perturbedState(rng, 2.0, 0.005, 0.02);
    const Vector y1 = perturbedState(rng, 2.5, 0.005, 0.02);
    Vector u(20);
    octane::ControllerStats stats;
    c.reset(0.0, y0);
    c.computeInput(2.0, y0, reference(), u, stats);
    octane::testing::AllocationCounter count;
    c.computeInput(2.5, y1, reference(), u, stats);
    EXPECT_EQ(count.allocations(), 0) << toString(a);
    if (a == RoverAllocator::OcaBox) {  // the QP ran and found active bounds
      EXPECT_EQ(stats.status, octane::SolveStatus::Success);
      EXPECT_GT(stats.iterations, 0);
      EXPECT_GT(c.boxQp().activeRowCount(), 0);
    }
  }
}

TEST(RoverAllocation, RejectsBadSettings) {
  RoverAllocationSettings s;
  s.weights.contact_force = 0.0;
  EXPECT_NE(octane::testing::messageOf([&] {
              RoverAllocationController c("c", model(), reference().load(), s);
            }).find("contact_force"),
            std::string::npos);
  s = {};
  s.joint_torque_limit[2] = -1.0;
  EXPECT_NE(octane::testing::messageOf([&] {
              RoverAllocationController c("c", model(), reference().load(), s);
            }).find("joint_torque_limit[2]"),
            std::string::npos);
  RoverAllocationController c("c", model(), reference().load());
  Vector y = model().nominalState(), u(20);
  y(3) = std::nan("");
  octane::ControllerStats stats;
  // A non-finite measured state never reaches the allocation: the controller boundary answers
  // with its fallback (here u_ref, no finite input yet) and says why.
  c.reset(0.0, model().nominalState());
  c.computeInput(0.0, y, reference(), u, stats);
  EXPECT_EQ(stats.status, octane::SolveStatus::Fallback);
  EXPECT_EQ(stats.non_finite, octane::NonFinite::State);
  EXPECT_TRUE(u.allFinite());
}

}  // namespace
