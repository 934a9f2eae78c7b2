#include "octane/formulations/lqr/lqr_controller.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/error.hpp"
#include "octane/core/linear_system.hpp"
#include "octane/core/problem.hpp"
#include "octane/core/reference.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace {

using octane::ConstantReference;
using octane::ControllerStats;
using octane::Matrix;
using octane::OptimalControlProblem;
using octane::Vector;
using octane::formulations::LqrController;
using octane::formulations::LqrSettings;
using octane::models::CartPole;

constexpr double kDt = 0.02;
const Vector kUpright = Vector::Zero(4);  // the operating point: upright, at rest, no force
const Vector kNoForce = Vector::Zero(1);

Matrix stateWeight() { return Eigen::Vector4d(10.0, 50.0, 1.0, 1.0).asDiagonal(); }
Matrix inputWeight() { return Matrix::Constant(1, 1, 0.1); }

std::unique_ptr<OptimalControlProblem> cartPoleProblem(const CartPole& model, int horizon = 50) {
  auto problem = std::make_unique<OptimalControlProblem>(model, horizon, kDt);
  problem->addStageCost(std::make_unique<octane::QuadraticStateCost>("state", stateWeight(), 1));
  problem->addStageCost(std::make_unique<octane::QuadraticInputCost>("input", 4, inputWeight()));
  return problem;
}

// Central-difference Jacobians of the cart-pole at (x, u), independent of the analytic ones.
void fdJacobians(const CartPole& model, const Vector& x, const Vector& u, Matrix& A, Matrix& B) {
  auto d = model.makeWorkspace();
  const double h = 1e-6;
  A.resize(4, 4);
  B.resize(4, 1);
  for (int i = 0; i < 4; ++i) {
    Vector xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    model.calc(xp, u, *d);
    const Vector fp = d->f;
    model.calc(xm, u, *d);
    A.col(i) = (fp - d->f) / (2.0 * h);
  }
  Vector up = u, um = u;
  up[0] += h;
  um[0] -= h;
  model.calc(x, up, *d);
  const Vector fp = d->f;
  model.calc(x, um, *d);
  B.col(0) = (fp - d->f) / (2.0 * h);
}

// The nonlinear cart-pole over one sample with the input held, by classic RK4 with substeps.
Vector simulateSample(const CartPole& model, const Vector& x, const Vector& u) {
  auto d = model.makeWorkspace();
  auto rates = [&](const Vector& z) {
    model.calc(z, u, *d);
    return Vector(d->f);
  };
  const int substeps = 10;
  const double h = kDt / substeps;
  Vector z = x;
  for (int s = 0; s < substeps; ++s) {
    const Vector k1 = rates(z);
    const Vector k2 = rates(z + 0.5 * h * k1);
    const Vector k3 = rates(z + 0.5 * h * k2);
    const Vector k4 = rates(z + h * k3);
    z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return z;
}

double spectralRadius(const Matrix& M) {
  return Eigen::EigenSolver<Matrix>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(LqrController, DiscreteModelIsTheZeroOrderHoldOfTheUprightLinearisation) {
  const CartPole model;
  const auto problem = cartPoleProblem(model);
  const LqrController lqr(*problem, kUpright, kNoForce);
  Matrix A, B;
  fdJacobians(model, Vector::Zero(4), Vector::Zero(1), A, B);
  Matrix Ad(4, 4), Bd(4, 1);
  octane::zeroOrderHold(A, B, kDt, Ad, Bd);
  // Central differences with h = 1e-6 are accurate to ~1e-9 here; the hold preserves that.
  EXPECT_LT((lqr.Ad() - Ad).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((lqr.Bd() - Bd).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(spectralRadius(lqr.Ad()), 1.0);  // upright is open-loop unstable
}

TEST(LqrController, GainIsTheDareGainAndStabilises) {
  const CartPole model;
  const auto problem = cartPoleProblem(model);
  const LqrController lqr(*problem, kUpright, kNoForce);
  const auto dare = octane::solvers::solveDare(lqr.Ad(), lqr.Bd(), stateWeight(), inputWeight());
  ASSERT_EQ(dare.status, octane::SolveStatus::Success);
  EXPECT_LT((lqr.gain() - dare.K).cwiseAbs().maxCoeff(), 1e-10 * dare.K.cwiseAbs().maxCoeff());
  EXPECT_LT((lqr.costToGo() - dare.P).cwiseAbs().maxCoeff(), 1e-10 * dare.P.cwiseAbs().maxCoeff());
  const Matrix closed_loop = lqr.Ad() - lqr.Bd() * lqr.gain();
  const auto eig = Eigen::EigenSolver<Matrix>(closed_loop, false).eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i) EXPECT_LT(std::abs(eig[i]), 1.0) << eig[i];
}

TEST(LqrController, ClosedLoopOnTheNonlinearCartPoleConverges) {
  const CartPole model;
  const auto problem = cartPoleProblem(model);
  LqrController lqr(*problem, kUpright, kNoForce);
  const ConstantReference upright(Vector::Zero(4), Vector::Zero(1));
  Vector x(4);
  x << 0.3, 0.25, 0.0, -0.2;  // 14 degrees off upright, cart displaced
  lqr.reset(0.0, x);
  Vector u(1);
  ControllerStats stats;
  double peak_angle = 0.0;
  for (int k = 0; k < 400; ++k) {  // 8 s
    lqr.computeInput(k * kDt, x, upright, u, stats);
    ASSERT_EQ(stats.status, octane::SolveStatus::Success);
    x = simulateSample(model, x, u);
    peak_angle = std::max(peak_angle, std::abs(x[1]));
  }
  EXPECT_LT(x.norm(), 1e-4) << x.transpose();
  EXPECT_LT(peak_angle, 0.5);
  // Without the controller the same start falls over, so the test is not passed by doing nothing.
  Vector y(4);
  y << 0.3, 0.25, 0.0, -0.2;
  for (int k = 0; k < 100; ++k) y = simulateSample(model, y, Vector::Zero(1));
  EXPECT_GT(std::abs(y[1]), 1.0);
}

TEST(LqrController, TracksAShiftedEquilibrium) {
  // Any cart position with the pole upright is an equilibrium; u = u_ref - K (x - x_ref).
  const CartPole model;
  const auto problem = cartPoleProblem(model);
  LqrController lqr(*problem, kUpright, kNoForce);
  Vector target = Vector::Zero(4);
  target[0] = 1.0;
  const ConstantReference shifted(target, Vector::Zero(1));
  Vector x = Vector::Zero(4);
  Vector u(1);
  ControllerStats stats;
  for (int k = 0; k < 500; ++k) {
    lqr.computeInput(k * kDt, x, shifted, u, stats);
    x = simulateSample(model, x, u);
  }
  EXPECT_LT((x - target).norm(), 1e-4) << x.transpose();
}

TEST(LqrController, FiniteHorizonGainTendsToTheDareGain) {
  const CartPole model;
  const auto infinite_problem = cartPoleProblem(model);
  const LqrController infinite(*infinite_problem, kUpright, kNoForce);
  LqrSettings finite;
  finite.infinite_horizon = false;
  double previous = INFINITY;
  for (int N : {10, 40, 160, 640}) {
    const auto problem = cartPoleProblem(model, N);
    const LqrController lqr(*problem, kUpright, kNoForce, finite);
    const double gap = (lqr.gain() - infinite.gain()).cwiseAbs().maxCoeff() /
                       infinite.gain().cwiseAbs().maxCoeff();
    EXPECT_LT(gap, previous) << "N=" << N;
    previous = gap;
  }
  EXPECT_LT(previous, 1e-9);
}

TEST(LqrController, ComputeInputDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  const CartPole model;
  const auto problem = cartPoleProblem(model);
  LqrController lqr(*problem, kUpright, kNoForce);
  const ConstantReference upright(Vector::Zero(4), Vector::Zero(1));
  Vector x(4);
  x << 0.1, 0.05, 0.0, 0.0;
  lqr.reset(0.0, x);
  Vector u(1);
  ControllerStats stats;
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 10; ++k) lqr.computeInput(k * kDt, x, upright, u, stats);
  EXPECT_EQ(count.allocations(), 0);
  EXPECT_NEAR(u[0], -(lqr.gain() * x)(0), 1e-14);
}

// A problem with input bounds: the law is clipped to them (as the experiment files' `lqr`), and
// saturate = false gives the unclipped law.
TEST(LqrController, ClipsToTheProblemsInputBoundsUnlessSaturateIsOff) {
  const CartPole model;
  auto problem = cartPoleProblem(model);
  problem->addStageConstraint(std::make_unique<octane::InputBounds>(
      "force", 4, Vector::Constant(1, -2.0), Vector::Constant(1, 3.0)));
  // A second, tighter upper bound: the box is the intersection.
  problem->addStageConstraint(std::make_unique<octane::InputBounds>(
      "force limit", 4, Vector::Constant(1, -5.0), Vector::Constant(1, 2.5)));
  LqrController clipped(*problem, kUpright, kNoForce);
  EXPECT_DOUBLE_EQ(clipped.inputLower()[0], -2.0);
  EXPECT_DOUBLE_EQ(clipped.inputUpper()[0], 2.5);
  LqrSettings off;
  off.saturate = false;
  LqrController free(*problem, kUpright, kNoForce, off);
  EXPECT_TRUE(std::isinf(free.inputUpper()[0]));
  const ConstantReference upright(Vector::Zero(4), Vector::Zero(1));
  Vector u(1);
  Vector v(1);
  ControllerStats stats;
  for (const double angle : {-0.4, -0.01, 0.01, 0.4}) {
    Vector x = Vector::Zero(4);
    x[1] = angle;
    clipped.reset(0.0, x);
    free.reset(0.0, x);
    clipped.computeInput(0.0, x, upright, u, stats);
    free.computeInput(0.0, x, upright, v, stats);
    EXPECT_NEAR(v[0], -(free.gain() * x)(0), 1e-12);
    EXPECT_DOUBLE_EQ(u[0], std::clamp(v[0], -2.0, 2.5)) << "angle " << angle;
  }
  // Large angles saturate: the test exercises both sides of the box.
  Vector x = Vector::Zero(4);
  x[1] = 0.4;
  free.computeInput(0.0, x, upright, v, stats);
  EXPECT_GT(std::abs(v[0]), 3.0);
}

TEST(LqrController, RefusesEmptyInputBounds) {
  const CartPole model;
  auto problem = cartPoleProblem(model);
  problem->addStageConstraint(std::make_unique<octane::InputBounds>(
      "a", 4, Vector::Constant(1, 1.0), Vector::Constant(1, 2.0)));
  problem->addStageConstraint(std::make_unique<octane::InputBounds>(
      "b", 4, Vector::Constant(1, 3.0), Vector::Constant(1, 4.0)));
  EXPECT_THROW(LqrController(*problem, kUpright, kNoForce), octane::Error);
}

// x' = (x0, u): the first state grows and the input cannot reach it.
class Unstabilisable final : public octane::ContinuousDynamics {
 public:
  Unstabilisable() : ContinuousDynamics("unstabilisable", 2, 1) {}

 protected:
  void doCalc(const octane::VectorCRef& x, const octane::VectorCRef& u, const octane::VectorCRef&,
              octane::DynamicsData& d) const override {
    d.f << x[0], u[0];
  }
  void doCalcDiff(const octane::VectorCRef& x, const octane::VectorCRef& u,
                  const octane::VectorCRef& p, octane::DynamicsData& d) const override {
    doCalc(x, u, p, d);
    d.fx << 1.0, 0.0, 0.0, 0.0;
    d.fu << 0.0, 1.0;
  }
};

TEST(LqrController, RefusesAnUnstabilisableProblem) {
  const Unstabilisable model;
  OptimalControlProblem problem(model, 10, kDt);
  problem.addStageCost(
      std::make_unique<octane::QuadraticStateCost>("state", Matrix::Identity(2, 2), 1));
  problem.addStageCost(std::make_unique<octane::QuadraticInputCost>("input", 2, inputWeight()));
  try {
    const LqrController lqr(problem, Vector::Zero(problem.nx()), Vector::Zero(problem.nu()));
    FAIL() << "an unstabilisable problem was accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("DARE"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

TEST(LqrController, RefusesAReferenceThatIsNotAnEquilibrium) {
  const CartPole model;
  auto problem = cartPoleProblem(model);
  // Pole tilted by 0.3 rad with no force is not an equilibrium: the pole falls.
  Vector x_ref = Vector::Zero(4);
  x_ref[1] = 0.3;
  try {
    const LqrController lqr(*problem, x_ref, kNoForce);
    FAIL() << "a non-equilibrium reference was accepted";
  } catch (const octane::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not an equilibrium"), std::string::npos) << e.what();
  }
}

}  // namespace
