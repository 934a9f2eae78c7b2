// The continuous-time parts of the problem in the multiple-shooting transcription: Lagrange
// terms integrated and scaled by the interval length (T / N when T is free), Mayer terms in
// (x_N, T), integral constraints, a free final time of the problem, bounds by state name, and
// mesh continuation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "octane/core/autodiff.hpp"
#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/core/rk4.hpp"
#include "octane/formulations/multiple_shooting/mesh_continuation.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::FreeFinalTime;
using octane::Matrix;
using octane::OptimalControlProblem;
using octane::SolveStatus;
using octane::Vector;
using octane::formulations::MultipleShootingNlp;
using octane::testing::messageOf;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The cart-pole with every continuous-time part at once: a quadratic and a nonlinear Lagrange
// term, a Mayer term coupling x_N with T, an integral constraint, and a discrete stage cost.
void addEverything(OptimalControlProblem& ocp) {
  ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(4, 4), 1),
                   0.5);
  ocp.addLagrangeTerm(std::make_unique<octane::QuadraticInputCost>("u", 4, Matrix::Identity(1, 1)),
                      0.3);
  ocp.addLagrangeTerm(octane::makeAutoDiffCost<4, 1>("nonlinear", [](const auto& x, const auto& u) {
    using std::cos;
    return cos(x[1]) * x[2] * x[2] + x[0] * u[0] * u[0];
  }));
  ocp.addMayerTerm(octane::makeAutoDiffCost<5, 0>("mayer", [](const auto& w, const auto&) {
    using std::sin;
    return w[4] * w[4] + sin(w[1]) * w[4] + w[0] * w[3];
  }));
  ocp.addIntegralConstraint(octane::makeAutoDiffConstraint<4, 1, 2>(
      "energy",
      [](const auto& x, const auto& u, auto& g) {
        g[0] = u[0] * u[0] + x[3] * x[3];
        g[1] = x[0] * u[0];
      },
      (Vector(2) << 0.0, -kInf).finished(), (Vector(2) << 3.0, 1.0).finished()));
  ocp.addInputBound("cart force", -20.0, 20.0);
}

TEST(ContinuousTime, DerivativesMatchFiniteDifferencesFixedAndFreeTime) {
  octane::models::CartPole model;
  for (bool free : {false, true}) {
    auto ocp = free ? std::make_unique<OptimalControlProblem>(
                          model, 6, FreeFinalTime{.lower = 0.2, .upper = 3.0, .guess = 0.8})
                    : std::make_unique<OptimalControlProblem>(model, 6, 0.1);
    addEverything(*ocp);
    MultipleShootingNlp nlp(*ocp, {}, octane::rk4Integrator({.substeps = 2}));
    EXPECT_EQ(nlp.m(), 6 * 4 + 2);
    Vector z = 0.5 * Vector::Random(nlp.n());
    if (free) z[nlp.finalTimeIndex()] = 0.8;
    const Vector lambda = Vector::Random(nlp.m());
    const auto check = octane::checkDerivatives(nlp, z, lambda);
    EXPECT_TRUE(check.passed) << (free ? "free T: " : "fixed T: ") << check.worst;
    EXPECT_EQ(nlp.constraintName(nlp.integralRow()), "integral of energy[0]");
  }
}

TEST(ContinuousTime, EvaluationsDoNotAllocate) {
  octane::models::CartPole model;
  OptimalControlProblem ocp(model, 6, FreeFinalTime{.lower = 0.2, .upper = 3.0, .guess = 0.8});
  addEverything(ocp);
  MultipleShootingNlp nlp(ocp);
  Vector z = 0.5 * Vector::Random(nlp.n());
  z[nlp.finalTimeIndex()] = 0.8;
  Vector grad(nlp.n()), g(nlp.m()), jac(nlp.jacobianPattern().nnz()),
      hess(nlp.hessianPattern().nnz());
  const Vector lambda = Vector::Random(nlp.m());
  nlp.objective(z);  // first touch
  octane::testing::AllocationCounter count;
  nlp.objective(z);
  nlp.gradient(z, grad);
  nlp.constraints(z, g);
  nlp.jacobianValues(z, jac);
  nlp.hessianValues(z, 1.0, lambda, hess);
  EXPECT_EQ(count.allocations(), 0);
}

// int_0^T u^2 dt for a constant u = c is T c^2 whatever N: a running cost summed over the nodes
// without the interval length (N c^2) or without T (T / N per interval) fails this.
TEST(ContinuousTime, LagrangeTermIsScaledByTheIntervalLength) {
  octane::models::DoubleIntegrator model(1.0);
  const double c = 0.7;
  for (int N : {4, 9}) {
    for (bool free : {false, true}) {
      const double T = free ? 3.0 : 2.0;
      auto ocp = free ? std::make_unique<OptimalControlProblem>(
                            model, N, FreeFinalTime{.lower = 1.0, .upper = 5.0})
                      : std::make_unique<OptimalControlProblem>(model, N, T / N);
      ocp->addLagrangeTerm(
          std::make_unique<octane::QuadraticInputCost>("u", 2, 2.0 * Matrix::Identity(1, 1)));
      MultipleShootingNlp nlp(*ocp);
      Vector z = Vector::Zero(nlp.n());
      for (int k = 0; k < N; ++k) z[nlp.inputIndex(k)] = c;
      if (free) z[nlp.finalTimeIndex()] = T;
      EXPECT_NEAR(nlp.objective(z), T * c * c, 1e-12) << "N = " << N << (free ? ", free T" : "");
      EXPECT_NEAR(nlp.finalTime(z), T, 1e-15);
    }
  }
}

// Minimum time without a dummy cost: the Mayer term T alone. Rest to rest over a unit distance
// with |u| <= 1 takes T* = 2 (bang-bang); the discrete optimum with N even is exactly 2.
TEST(ContinuousTime, MinimumTimeWithAMayerTermOnly) {
  octane::models::DoubleIntegrator model(1.0);
  OptimalControlProblem ocp(model, 20, FreeFinalTime{.lower = 0.5, .upper = 10.0, .guess = 3.0});
  ocp.addMayerTerm(
      octane::makeAutoDiffCost<3, 0>("T", [](const auto& w, const auto&) { return w[2]; }));
  ocp.addInputBound("force", -1.0, 1.0);
  ocp.addTerminalConstraint(
      std::make_unique<octane::StateBounds>("target", Vector::Unit(2, 0), Vector::Unit(2, 0), 1));
  MultipleShootingNlp nlp(ocp);
  nlp.setInitialState(Vector::Zero(2));
  nlp.setInitialGuessBySimulation(Matrix::Zero(1, 20), 3.0);
  octane::solvers::IpoptSolver ipopt;
  const auto r = ipopt.solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_NEAR(nlp.finalTime(r.x), 2.0, 1e-6);
  EXPECT_NEAR(r.objective, 2.0, 1e-6);
}

TEST(ContinuousTime, ClearErrors) {
  octane::models::DoubleIntegrator model(1.0);
  // A free final time without bounds.
  const std::string no_bounds =
      messageOf([&] { OptimalControlProblem ocp(model, 10, FreeFinalTime{}); });
  EXPECT_NE(no_bounds.find("free final time T"), std::string::npos) << no_bounds;
  EXPECT_NE(no_bounds.find("lower bound is required"), std::string::npos) << no_bounds;
  const std::string no_upper = messageOf(
      [&] { OptimalControlProblem ocp(model, 10, FreeFinalTime{.lower = 1.0, .upper = kInf}); });
  EXPECT_NE(no_upper.find("free final time T: the upper bound"), std::string::npos) << no_upper;
  // A path constraint on a state that does not exist.
  OptimalControlProblem ocp(model, 10, 0.1);
  const std::string no_state = messageOf([&] { ocp.addStateBound("speed", -1.0, 1.0); });
  EXPECT_NE(no_state.find("'speed'"), std::string::npos) << no_state;
  EXPECT_NE(no_state.find("'position', 'velocity'"), std::string::npos) << no_state;
  const std::string no_input = messageOf([&] { ocp.addInputBound("torque", -1.0, 1.0); });
  EXPECT_NE(no_input.find("'torque'"), std::string::npos) << no_input;
  // A Mayer term of the wrong size names itself.
  const std::string mayer = messageOf([&] {
    ocp.addMayerTerm(std::make_unique<octane::QuadraticStateCost>("xN", Matrix::Identity(2, 2), 1));
  });
  EXPECT_NE(mayer.find("Mayer term 'xN'"), std::string::npos) << mayer;
  // Two free final times at once.
  OptimalControlProblem free(model, 10, FreeFinalTime{.lower = 1.0, .upper = 2.0});
  free.addMayerTerm(
      octane::makeAutoDiffCost<3, 0>("T", [](const auto& w, const auto&) { return w[2]; }));
  octane::formulations::MultipleShootingSettings s;
  s.free_final_time = true;
  const std::string both = messageOf([&] { MultipleShootingNlp nlp(free, s); });
  EXPECT_NE(both.find("free both in the problem"), std::string::npos) << both;
  // MPC over a free final time.
  const std::string mpc = messageOf([&] {
    octane::formulations::MultipleShootingController c(
        "mpc", free, std::make_unique<octane::solvers::IpoptSolver>());
  });
  EXPECT_NE(mpc.find("free final time"), std::string::npos) << mpc;
  // A problem with no cost at all is still refused; a Mayer term alone is a cost.
  OptimalControlProblem empty(model, 10, 0.1);
  EXPECT_NE(messageOf([&] { empty.validate(); }).find("no cost terms"), std::string::npos);
}

// The coarse solution warm-starts the fine grid: the same optimum as a cold fine solve, in no
// more Ipopt iterations.
TEST(ContinuousTime, MeshContinuationReachesTheColdOptimumFaster) {
  octane::models::DoubleIntegrator model(1.0);
  auto make = [&](int N) {
    auto ocp = std::make_unique<OptimalControlProblem>(
        model, N, FreeFinalTime{.lower = 0.5, .upper = 10.0, .guess = 2.0});
    ocp->addLagrangeTerm(octane::makeAutoDiffCost<2, 1>(
        "time and effort", [](const auto&, const auto& u) { return 1.0 + u[0] * u[0]; }));
    ocp->addStateBound("velocity", -kInf, 0.5);
    ocp->addTerminalConstraint(
        std::make_unique<octane::StateBounds>("target", Vector::Unit(2, 0), Vector::Unit(2, 0), 1));
    return ocp;
  };
  auto coarse_ocp = make(10);
  auto fine_ocp = make(80);
  MultipleShootingNlp coarse(*coarse_ocp);
  MultipleShootingNlp fine(*fine_ocp);
  coarse.setInitialState(Vector::Zero(2));
  fine.setInitialState(Vector::Zero(2));
  coarse.setInitialGuessBySimulation(Matrix::Zero(1, 10), 2.0);
  octane::solvers::IpoptSettings cold_settings;
  cold_settings.tolerance = 1e-10;
  octane::solvers::IpoptSettings warm_settings = cold_settings;
  warm_settings.warm_start = true;
  warm_settings.mu_init = 1e-6;
  octane::solvers::IpoptSolver cold(cold_settings);
  octane::solvers::IpoptSolver warm(warm_settings);
  const auto r = octane::formulations::solveWithMeshContinuation(coarse, cold, fine, warm);
  ASSERT_EQ(r.coarse.status, SolveStatus::Success) << r.coarse.solver_status;
  ASSERT_EQ(r.fine.status, SolveStatus::Success) << r.fine.solver_status;

  MultipleShootingNlp fine_cold(*fine_ocp);
  fine_cold.setInitialState(Vector::Zero(2));
  fine_cold.setInitialGuessBySimulation(Matrix::Zero(1, 80), 2.0);
  const auto rc = cold.solve(fine_cold);
  ASSERT_EQ(rc.status, SolveStatus::Success) << rc.solver_status;
  EXPECT_NEAR(r.fine.objective, rc.objective, 1e-8);
  EXPECT_NEAR(fine.finalTime(r.fine.x), fine_cold.finalTime(rc.x), 1e-6);
  EXPECT_LT(r.fine.iterations, rc.iterations);
  std::cout << "[mesh continuation] fine from coarse: " << r.fine.iterations
            << " iterations; cold: " << rc.iterations << "\n";
}

}  // namespace

namespace {

// A free model parameter: x'' = b u with the gain b in [0.5, 2] a decision variable. In minimum
// time from rest to rest over a unit distance with |u| <= 1, T = 2 / sqrt(b): the optimum takes
// the largest gain, b* = 2, T* = sqrt(2).
auto gainModel() {
  return octane::makeAutoDiffDynamics<2, 1, 1>(
      "gain",
      [](const auto& x, const auto& u, const auto& p, auto& xdot) {
        xdot[0] = x[1];
        xdot[1] = p[0] * u[0];
      },
      {"position", "velocity"}, {"command"}, Vector::Constant(1, 1.0));
}

TEST(ContinuousTime, FreeParameterDerivativesAndOptimum) {
  auto model = gainModel();
  OptimalControlProblem ocp(*model, 20, FreeFinalTime{.lower = 0.5, .upper = 10.0, .guess = 3.0});
  ocp.addMayerTerm(
      octane::makeAutoDiffCost<3, 0>("T", [](const auto& w, const auto&) { return w[2]; }));
  ocp.addLagrangeTerm(
      std::make_unique<octane::QuadraticInputCost>("u", 2, 1e-3 * Matrix::Identity(1, 1)));
  ocp.addIntegralConstraint(octane::makeAutoDiffConstraint<2, 1, 1>(
      "travel", [](const auto& x, const auto&, auto& g) { g[0] = x[1]; },
      Vector::Constant(1, -kInf), Vector::Constant(1, kInf)));
  ocp.addInputBound("command", -1.0, 1.0);
  ocp.addFreeParameter(0, 0.5, 2.0);
  ocp.addTerminalConstraint(
      std::make_unique<octane::StateBounds>("target", Vector::Unit(2, 0), Vector::Unit(2, 0), 1));
  MultipleShootingNlp nlp(ocp);
  EXPECT_EQ(nlp.n(), 20 * 3 + 2 + 1 + 1);
  EXPECT_EQ(nlp.variableName(nlp.parameterIndex(0)), "p[0] (free parameter)");
  Vector z = 0.5 * Vector::Random(nlp.n());
  z[nlp.finalTimeIndex()] = 2.0;
  z[nlp.parameterIndex(0)] = 1.2;
  const auto check = octane::checkDerivatives(nlp, z, Vector::Random(nlp.m()));
  EXPECT_TRUE(check.passed) << check.worst;

  nlp.setInitialState(Vector::Zero(2));
  nlp.setInitialGuessBySimulation(Matrix::Zero(1, 20), 3.0);
  octane::solvers::IpoptSolver ipopt;
  const auto r = ipopt.solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_NEAR(nlp.freeParameters(r.x)[0], 2.0, 1e-6);
  EXPECT_NEAR(nlp.finalTime(r.x), std::sqrt(2.0), 1e-3);  // the small effort term shifts it

  // Without quadratures and with a fixed final time (the other branch of the shooting ODE).
  OptimalControlProblem plain(*model, 5, 0.2);
  plain.addStageCost(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(2, 2), 1));
  plain.addFreeParameter(0, 0.5, 2.0, 1.5);
  MultipleShootingNlp plain_nlp(plain);
  Vector zp = 0.5 * Vector::Random(plain_nlp.n());
  zp[plain_nlp.parameterIndex(0)] = 0.9;
  const auto plain_check = octane::checkDerivatives(plain_nlp, zp, Vector::Random(plain_nlp.m()));
  EXPECT_TRUE(plain_check.passed) << plain_check.worst;

  const std::string bad = messageOf([&] { ocp.addFreeParameter(3, 0.0, 1.0); });
  EXPECT_NE(bad.find("free parameter p[3]: model 'gain' has 1 parameters"), std::string::npos)
      << bad;
  EXPECT_NE(messageOf([&] { ocp.addFreeParameter(0, 0.0, 1.0); }).find("free already"),
            std::string::npos);
}

}  // namespace

namespace {

using octane::formulations::InputInterpolation;
using octane::formulations::MultipleShootingSettings;

TEST(ContinuousTime, PiecewiseLinearInputsDerivatives) {
  octane::models::CartPole model;
  MultipleShootingSettings s;
  s.inputs = InputInterpolation::PiecewiseLinear;
  // Everything at once: quadratures, Mayer term, free T and a free parameter (the pole mass).
  OptimalControlProblem full(model, 5, FreeFinalTime{.lower = 0.2, .upper = 3.0, .guess = 0.8});
  addEverything(full);
  full.addFreeParameter(octane::models::CartPole::kPoleMass, 0.05, 0.5);
  // And without quadratures, with a fixed final time.
  OptimalControlProblem plain(model, 5, 0.1);
  plain.addStageCost(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(4, 4), 1));
  plain.addInputBound("cart force", -20.0, 20.0);
  for (OptimalControlProblem* ocp : {&full, &plain}) {
    MultipleShootingNlp nlp(*ocp, s, octane::rk4Integrator({.substeps = 2}));
    EXPECT_EQ(nlp.inputColumns(), 6);
    EXPECT_EQ(nlp.variableName(nlp.inputIndex(5)), "u_5[cart force]");
    EXPECT_EQ(nlp.variableUpper()[nlp.inputIndex(5)], 20.0);  // input bounds on u_N too
    Vector z = 0.5 * Vector::Random(nlp.n());
    if (nlp.freeFinalTime()) z[nlp.finalTimeIndex()] = 0.8;
    if (nlp.freeParameterCount() > 0) z[nlp.parameterIndex(0)] = 0.2;
    const auto check = octane::checkDerivatives(nlp, z, Vector::Random(nlp.m()));
    EXPECT_TRUE(check.passed) << check.worst;
  }
}

// The least-effort rest-to-rest move has a linear input, which piecewise-linear inputs represent
// exactly: J_N = 12 d^2 / T^3 = 12 on any grid (RK4 integrates the cubic states and the quadratic
// integrand exactly), where held inputs are off by O(1/N^2).
TEST(ContinuousTime, PiecewiseLinearInputsRepresentALinearOptimumExactly) {
  octane::models::DoubleIntegrator model(1.0);
  for (int N : {2, 5}) {
    OptimalControlProblem ocp(model, N, 1.0 / N);
    ocp.addLagrangeTerm(
        std::make_unique<octane::QuadraticInputCost>("u", 2, 2.0 * Matrix::Identity(1, 1)));
    ocp.addTerminalConstraint(
        std::make_unique<octane::StateBounds>("target", Vector::Unit(2, 0), Vector::Unit(2, 0), 1));
    double J[2];
    for (int linear : {0, 1}) {
      MultipleShootingSettings s;
      s.inputs =
          linear ? InputInterpolation::PiecewiseLinear : InputInterpolation::PiecewiseConstant;
      MultipleShootingNlp nlp(ocp, s);
      nlp.setInitialState(Vector::Zero(2));
      nlp.setInitialGuessBySimulation(Matrix::Zero(1, N));
      octane::solvers::IpoptSettings is;
      is.tolerance = 1e-12;
      const auto r = octane::solvers::IpoptSolver(is).solve(nlp);
      ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
      J[linear] = r.objective;
      if (linear) {
        const Matrix U = nlp.inputs(r.x);
        ASSERT_EQ(U.cols(), N + 1);
        for (int k = 0; k <= N; ++k)
          EXPECT_NEAR(U(0, k), 6.0 - 12.0 * k / N, 1e-6);  // u = 6 - 12 t
      }
    }
    EXPECT_NEAR(J[1], 12.0, 1e-8) << "N = " << N;
    EXPECT_GT(J[0] - 12.0, 0.1 / (N * N)) << "N = " << N;
  }
  // Not for MPC.
  octane::formulations::MultipleShootingMpcSettings mpc;
  mpc.shooting.inputs = InputInterpolation::PiecewiseLinear;
  EXPECT_NE(messageOf([&] { mpc.validate(); }).find("shooting.inputs"), std::string::npos);
}

}  // namespace
