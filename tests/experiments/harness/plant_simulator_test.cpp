#include "octane/experiments/harness/plant_simulator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace octane::experiments {
namespace {

// Pendulum with a torque input and parameters p = (length L, damping c):
// theta' = omega, omega' = -(g / L) sin(theta) - c omega + u.
class PendulumModel final : public ContinuousDynamics {
 public:
  PendulumModel() : ContinuousDynamics("test pendulum", 2, 1, 2) {
    setDefaultParameters((Vector(2) << 1.2, 0.3).finished());
  }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override {
    d.f[0] = x[1];
    d.f[1] = -(9.81 / p[0]) * std::sin(x[0]) - p[1] * x[1] + u[0];
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    d.fx << 0.0, 1.0, -(9.81 / p[0]) * std::cos(x[0]), -p[1];
    d.fu << 0.0, 1.0;
    d.fp << 0.0, 0.0, (9.81 / (p[0] * p[0])) * std::sin(x[0]), -x[1];
  }
};

// q' = v, v' = u, but the model is NaN once q > 1 (e.g. it left its valid region).
class BreaksDownModel final : public ContinuousDynamics {
 public:
  BreaksDownModel() : ContinuousDynamics("breaks-down", 2, 1) {}

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
              DynamicsData& d) const override {
    d.f[0] = x[1];
    d.f[1] = x[0] > 1.0 ? std::numeric_limits<double>::quiet_NaN() : u[0];
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    d.fx << 0.0, 1.0, 0.0, 0.0;
    d.fu << 0.0, 1.0;
  }
};

template <class Fn>
void expectError(Fn&& fn, std::initializer_list<const char*> fragments) {
  try {
    fn();
    ADD_FAILURE() << "expected octane::Error";
  } catch (const Error& e) {
    for (const char* f : fragments) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
          << "message '" << e.what() << "' lacks '" << f << "'";
    }
  }
}

TEST(PlantSimulator, TestModelDerivativesAreRight) {
  PendulumModel model;
  const auto check = checkDerivatives(model, (Vector(2) << 0.7, -0.3).finished(),
                                      (Vector(1) << 0.4).finished(), model.defaultParameters());
  EXPECT_TRUE(check.passed) << check.worst;
}

// The double integrator's sample map is a polynomial: x+ = (q + v dt + u dt^2 / (2m), v + u dt / m),
// A = [1 dt; 0 1], B = [dt^2 / (2m); dt / m]. Each step restarts CVODE at order 1, which is not
// exact for the quadratic q(t), so each step carries a local error up to ~rtol |x| = 1e-10: 20
// steps stay within 1e-8 (measured 1.4e-9).
TEST(PlantSimulator, DoubleIntegratorStepIsExact) {
  models::DoubleIntegrator model(2.0);
  PlantSimulator plant(model);
  Vector x(2), u(1);
  x << 0.5, -1.0;
  u << 3.0;
  const double dt = 0.05;
  double t = 0.0;
  Vector expected = x;
  for (int k = 0; k < 20; ++k, t += dt) {
    plant.step(t, dt, x, u);
    expected << expected[0] + expected[1] * dt + u[0] * dt * dt / 4.0,
        expected[1] + u[0] * dt / 2.0;
  }
  EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_EQ(plant.stats().calls, 20);
  EXPECT_GT(plant.stats().jacobian_evaluations, 0);  // the model's fx drives Newton

  Matrix A(2, 2), B(2, 1);
  plant.stepWithSensitivities(t, dt, x, u, A, B);
  EXPECT_LT((A - (Matrix(2, 2) << 1.0, dt, 0.0, 1.0).finished()).norm(), 1e-10);
  EXPECT_LT((B - (Matrix(2, 1) << dt * dt / 4.0, dt / 2.0).finished()).norm(), 1e-10);
}

// A and B of a nonlinear model against central differences of step() itself (h = 1e-5, CVODE at
// rtol 1e-12 so its step-selection noise ~1e-12/1e-5 stays far below the 1e-6 asserted).
TEST(PlantSimulator, SensitivitiesMatchFiniteDifferences) {
  PendulumModel model;
  solvers::CvodeSettings settings;
  settings.rtol = 1e-12;
  settings.atol = 1e-14;
  PlantSimulator plant(model, settings);
  Vector x0(2), u(1);
  x0 << 0.9, -0.5;
  u << 0.7;
  const double t = 1.0, dt = 0.1;
  Vector x = x0;
  Matrix A(2, 2), B(2, 1);
  plant.stepWithSensitivities(t, dt, x, u, A, B);
  Vector x_plain = x0;
  plant.step(t, dt, x_plain, u);
  EXPECT_LT((x - x_plain).lpNorm<Eigen::Infinity>(), 1e-11);

  const double h = 1e-5;
  Matrix fd_A(2, 2), fd_B(2, 1);
  for (int j = 0; j < 3; ++j) {
    Vector xp = x0, xm = x0, up = u, um = u;
    if (j < 2) {
      xp[j] += h;
      xm[j] -= h;
    } else {
      up[0] += h;
      um[0] -= h;
    }
    plant.step(t, dt, xp, up);
    plant.step(t, dt, xm, um);
    (j < 2 ? fd_A.col(j) : fd_B.col(0)) = (xp - xm) / (2.0 * h);
  }
  EXPECT_LT((A - fd_A).lpNorm<Eigen::Infinity>(), 1e-6) << A << "\n" << fd_A;
  EXPECT_LT((B - fd_B).lpNorm<Eigen::Infinity>(), 1e-6) << B << "\n" << fd_B;
}

TEST(PlantSimulator, ExplicitParametersAreUsed) {
  PendulumModel model;
  PlantSimulator plant(model);
  Vector x0(2), u(1);
  x0 << 0.9, 0.0;
  u << 0.0;
  Vector x_default = x0, x_same = x0, x_long = x0;
  plant.step(0.0, 0.2, x_default, u);
  plant.step(0.0, 0.2, x_same, u, model.defaultParameters());
  plant.step(0.0, 0.2, x_long, u, (Vector(2) << 5.0, 0.3).finished());
  EXPECT_LT((x_default - x_same).norm(), 1e-14);
  // A longer pendulum swings slower: it has fallen less after 0.2 s.
  EXPECT_GT(x_long[0], x_default[0] + 1e-3);
}

TEST(PlantSimulator, BadInputIsReported) {
  PendulumModel model;
  PlantSimulator plant(model);
  Vector x(2), u(1);
  x << 0.1, 0.0;
  u << 0.0;
  Vector x3(3);
  x3.setZero();
  expectError([&] { plant.step(0.0, 0.01, x3, u); }, {"test pendulum", "state x", "size 2"});
  expectError([&] { plant.step(0.0, 0.01, x, Vector(2)); }, {"test pendulum", "input u"});
  Vector nan_u = u;
  nan_u[0] = std::nan("");
  expectError([&] { plant.step(0.0, 0.01, x, nan_u); }, {"input u", "entry 0"});
  expectError([&] { plant.step(0.0, 0.0, x, u); }, {"dt", "positive"});
  expectError([&] { plant.step(0.0, -0.01, x, u); }, {"dt", "positive"});
  expectError([&] { plant.step(0.0, std::nan(""), x, u); }, {"dt"});
  expectError([&] { plant.step(std::nan(""), 0.01, x, u); }, {"time t"});
  expectError([&] { plant.step(0.0, 0.01, x, u, Vector(1)); }, {"model parameters p", "size 2"});
  Matrix A(2, 2), B_bad(2, 2);
  expectError([&] { plant.stepWithSensitivities(0.0, 0.01, x, u, A, B_bad); }, {"B", "2 x 1"});
  solvers::CvodeSettings bad;
  bad.rtol = -1.0;
  expectError([&] { PlantSimulator p(model, bad); }, {"rtol"});
}

// q starts at 0.9 with v = 1: the model turns NaN at t ~ 0.1 into the step. The error names the
// model, CVODE's flag and the time, and returns promptly.
TEST(PlantSimulator, ModelFailureNamesTimeAndStatus) {
  BreaksDownModel model;
  PlantSimulator plant(model);
  Vector x(2), u(1);
  x << 0.9, 1.0;
  u << 0.0;
  const auto start = std::chrono::steady_clock::now();
  expectError([&] { plant.step(2.0, 0.5, x, u); },
              {"breaks-down", "CV_", "at t = 2.1", "x'[1] = nan"});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

// A step budget spent within one sample: the message names the budget, the key that raises it and
// the tolerances (%g: "1e-10", not "0.000000"); other failures do not mention it.
TEST(PlantSimulator, StepBudgetFailureNamesTheKeyToRaise) {
  models::DoubleIntegrator model(1.0);
  solvers::CvodeSettings settings;
  settings.max_steps = 2;
  PlantSimulator plant(model, settings);
  Vector x(2), u(1);
  x << 0.0, 1.0;
  u << 1.0;
  expectError([&] { plant.step(0.0, 10.0, x, u); },
              {"CV_TOO_MUCH_WORK", "max_steps = 2", "raise [plant] max_steps", "rtol = 1e-10",
               "atol = 1e-12"});
  BreaksDownModel breaks;
  PlantSimulator other(breaks);
  x << 0.9, 1.0;
  u << 0.0;
  try {
    other.step(2.0, 0.5, x, u);
    ADD_FAILURE() << "expected a failure";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find("max_steps"), std::string::npos) << e.what();
  }
}

TEST(PlantSimulator, StepDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  PendulumModel model;
  PlantSimulator plant(model);
  Vector x(2), u(1);
  x << 0.3, 0.0;
  u << 0.2;
  Matrix A(2, 2), B(2, 1);
  plant.stepWithSensitivities(0.0, 0.01, x, u, A, B);
  octane::testing::AllocationCounter count;
  double t = 0.01;
  for (int k = 0; k < 50; ++k, t += 0.01) {
    plant.step(t, 0.01, x, u);
    plant.step(t, 0.01, x, u, model.defaultParameters());
    plant.stepWithSensitivities(t, 0.01, x, u, A, B);
  }
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
}  // namespace octane::experiments
