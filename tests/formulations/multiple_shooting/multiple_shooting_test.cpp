#include "octane/formulations/multiple_shooting.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/models/cart_pole.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "validation_models.hpp"

namespace {

using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;
using octane::formulations::MultipleShootingNlp;
using octane::formulations::MultipleShootingSettings;
using octane::testing::GoddardRocket;
using octane::testing::RobotArm;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string messageOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const octane::Error& e) {
    return e.what();
  }
  return "";
}

// Cart-pole with input bounds, a nonlinear path constraint |cart velocity * force| <= 5 and a
// terminal cost: every block of the Jacobian is exercised.
struct CartPoleSetup {
  octane::models::CartPole model;
  octane::OptimalControlProblem ocp{model, 8, 0.1};
  CartPoleSetup() {
    ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>("x", Matrix::Identity(4, 4), 1));
    ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("u", 4, Matrix::Identity(1, 1)), 0.1);
    ocp.addTerminalCost(
        std::make_unique<octane::QuadraticStateCost>("xN", 10.0 * Matrix::Identity(4, 4), 1));
    ocp.addStageConstraint(
        std::make_unique<octane::InputBounds>("force", 4, Vector::Constant(1, -20.0), Vector::Constant(1, 20.0)));
    ocp.addStageConstraint(std::make_unique<octane::NonlinearConstraint>(
        "power", 4, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0),
        [](const octane::VectorCRef& x, const octane::VectorCRef& u, octane::VectorRef g) {
          g[0] = x[2] * u[0];
        },
        [](const octane::VectorCRef& x, const octane::VectorCRef& u, octane::VectorRef g,
           octane::MatrixRef gx, octane::MatrixRef gu) {
          g[0] = x[2] * u[0];
          gx.setZero();
          gx(0, 2) = u[0];
          gu(0, 0) = x[2];
        }));
    ocp.addTerminalConstraint(std::make_unique<octane::LinearConstraint>(
        "final angle", (Matrix(1, 4) << 0, 1, 0, 0).finished(),
        Matrix::Zero(1, 1), Vector::Constant(1, 0.0), Vector::Constant(1, 0.0)));
  }
};

TEST(MultipleShootingNlp, JacobianMatchesFiniteDifferencesFixedAndFreeTime) {
  for (bool free_time : {false, true}) {
    CartPoleSetup s;
    MultipleShootingSettings settings;
    settings.free_final_time = free_time;
    settings.substeps = 2;
    settings.initial_final_time = 0.9;
    MultipleShootingNlp nlp(s.ocp, settings);
    EXPECT_EQ(nlp.n(), 8 * 5 + 4 + (free_time ? 1 : 0));
    EXPECT_EQ(nlp.m(), 8 * (1 + 4) + 1);
    Eigen::VectorXd z = Vector::Random(nlp.n());
    if (free_time) z[nlp.finalTimeIndex()] = 0.9;
    const Vector lambda = Vector::Random(nlp.m());
    const auto check = octane::checkDerivatives(nlp, z, lambda);
    EXPECT_TRUE(check.passed) << (free_time ? "free time: " : "fixed time: ") << check.worst;
  }
}

TEST(MultipleShootingNlp, EvaluationsDoNotAllocate) {
  CartPoleSetup s;
  MultipleShootingSettings settings;
  settings.free_final_time = true;
  MultipleShootingNlp nlp(s.ocp, settings);
  Vector z = Vector::Random(nlp.n());
  z[nlp.finalTimeIndex()] = 1.0;
  Vector grad(nlp.n()), g(nlp.m()), jac(nlp.jacobianPattern().nnz());
  Vector hess(nlp.hessianPattern().nnz()), lambda = Vector::Random(nlp.m());
  nlp.objective(z);
  octane::testing::AllocationCounter count;
  for (int k = 0; k < 3; ++k) {
    z[0] += 0.01;
    nlp.objective(z);
    nlp.gradient(z, grad);
    nlp.constraints(z, g);
    nlp.jacobianValues(z, jac);
    nlp.hessianValues(z, 1.0, lambda, hess);
  }
  EXPECT_EQ(count.allocations(), 0);
}

TEST(MultipleShootingNlp, NamesBoundsAndLayout) {
  CartPoleSetup s;
  MultipleShootingNlp nlp(s.ocp);
  nlp.setInitialState(Vector::Zero(4));
  EXPECT_EQ(nlp.variableLower()[nlp.inputIndex(3)], -20.0);
  EXPECT_EQ(nlp.variableUpper()[nlp.inputIndex(3)], 20.0);
  EXPECT_EQ(nlp.variableLower()[1], 0.0);  // x_0 fixed
  EXPECT_EQ(nlp.variableName(nlp.stateIndex(2) + 1), "x_2[" + s.model.stateNames()[1] + "]");
  EXPECT_EQ(nlp.constraintName(5 * 3), "power[0] at node 3");
  EXPECT_NE(nlp.constraintName(5 * 3 + 2).find("continuity 3->4"), std::string::npos);
  EXPECT_NE(nlp.constraintName(nlp.m() - 1).find("at the final node"), std::string::npos);
}

TEST(MultipleShootingNlp, RejectsBadInput) {
  octane::models::CartPole model;
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem ocp(model, 0, 0.1); }).find("horizon"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { octane::OptimalControlProblem ocp(model, 10, -0.1); }).find("dt"),
            std::string::npos);
  CartPoleSetup s;
  MultipleShootingSettings bad;
  bad.substeps = 0;
  EXPECT_NE(messageOf([&] { MultipleShootingNlp nlp(s.ocp, bad); }).find("substeps"),
            std::string::npos);
  bad = MultipleShootingSettings{};
  bad.free_final_time = true;
  bad.min_final_time = -1.0;
  EXPECT_NE(messageOf([&] { MultipleShootingNlp nlp(s.ocp, bad); }).find("min_final_time"),
            std::string::npos);
  MultipleShootingNlp nlp(s.ocp);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(messageOf([&] { nlp.setInitialState(Eigen::Vector4d(0, nan, 0, 0)); })
                .find("initial state: entry 1 is nan"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { nlp.setInitialTrajectory(Matrix::Zero(4, 8), Matrix::Zero(1, 8)); })
                .find("expected a 4 x 9 matrix"),
            std::string::npos);
  EXPECT_NE(messageOf([&] { nlp.setInitialState(Vector::Zero(3)); }).find("expected size 4"),
            std::string::npos);
  octane::formulations::MultipleShootingMpcSettings mpc;
  mpc.shooting.free_final_time = true;
  EXPECT_NE(messageOf([&] { octane::formulations::MultipleShootingController c(s.ocp, mpc); })
                .find("fixed horizon"),
            std::string::npos);
}

// --- COPS Goddard rocket: maximise the final height, free final time ---------------------------
double solveGoddard(int N, int* iterations = nullptr) {
  GoddardRocket model;
  octane::OptimalControlProblem ocp(model, N, 1.0 / N);
  ocp.addStageConstraint(std::make_unique<octane::InputBounds>(
      "thrust", 3, Vector::Constant(1, 0.0), Vector::Constant(1, GoddardRocket::T_max)));
  ocp.addStageConstraint(std::make_unique<octane::StateBounds>(
      "state bounds", Eigen::Vector3d(GoddardRocket::h0, 0.0, GoddardRocket::m_f),
      Eigen::Vector3d(kInf, kInf, GoddardRocket::m0), 1));
  ocp.addTerminalConstraint(std::make_unique<octane::StateBounds>(
      "final mass", Eigen::Vector3d(-kInf, -kInf, GoddardRocket::m_f),
      Eigen::Vector3d(kInf, kInf, GoddardRocket::m_f), 1));
  ocp.addTerminalCost(std::make_unique<octane::testing::LinearStateCost>(
      "final height", Eigen::Vector3d(-1.0, 0.0, 0.0), 1));
  MultipleShootingSettings settings;
  settings.free_final_time = true;
  settings.final_time_weight = 0.0;
  settings.min_final_time = 0.01;
  settings.max_final_time = 1.0;
  settings.initial_final_time = 1.0;
  MultipleShootingNlp nlp(ocp, settings);
  nlp.setInitialState(Eigen::Vector3d(GoddardRocket::h0, GoddardRocket::v0, GoddardRocket::m0));
  // COPS's initial estimate: h = 1, v = tau (1 - tau), linear mass, half thrust, t_f = 1.
  Matrix X(3, N + 1);
  for (int k = 0; k <= N; ++k) {
    const double tau = static_cast<double>(k) / N;
    X.col(k) << 1.0, tau * (1.0 - tau), (GoddardRocket::m_f - GoddardRocket::m0) * tau + GoddardRocket::m0;
  }
  nlp.setInitialTrajectory(X, Matrix::Constant(1, N, GoddardRocket::T_max / 2.0), 1.0);
  octane::solvers::IpoptSettings ipopt_settings;
  ipopt_settings.tolerance = 1e-8;
  octane::solvers::IpoptSolver ipopt(ipopt_settings);
  const auto r = ipopt.solve(nlp);
  EXPECT_EQ(r.status, SolveStatus::Success) << "N = " << N << ": " << r.solver_status;
  std::cout << "[" << model.name() << "] N = " << N << ": " << r.iterations << " iterations, "
            << r.timing.total << " s (integration " << r.timing.integration << " s)\n";
  if (iterations != nullptr) *iterations = r.iterations;
  return -r.objective;
}

TEST(MultipleShootingValidation, GoddardRocketFinalHeight) {
  constexpr double kPublished = 1.01283;  // COPS 3.0, nh = 400
  const double h100 = solveGoddard(100);
  const double h200 = solveGoddard(200);
  EXPECT_NEAR(h200, kPublished, 1e-3 * kPublished) << "h(100) = " << h100;
  // Converges as N grows: the finer grid is closer to the published value.
  EXPECT_LE(std::abs(h200 - kPublished), std::abs(h100 - kPublished) + 1e-6);
  std::cout.precision(8);
  std::cout << "[goddard] h_f(N=100) = " << h100 << ", h_f(N=200) = " << h200 << "\n";
}

// --- COPS robot arm: minimum time --------------------------------------------------------------
double solveRobotArm(int N, int* iterations = nullptr) {
  RobotArm model;
  const double pi = std::numbers::pi;
  octane::OptimalControlProblem ocp(model, N, 1.0 / N);
  ocp.addStageConstraint(std::make_unique<octane::InputBounds>("torque", 6, Vector::Constant(3, -1.0),
                                                               Vector::Constant(3, 1.0)));
  Vector lo(6), hi(6);
  lo << 0.0, -pi, 0.0, -kInf, -kInf, -kInf;
  hi << RobotArm::L, pi, pi, kInf, kInf, kInf;
  ocp.addStageConstraint(std::make_unique<octane::StateBounds>("arm bounds", lo, hi, 3));
  Vector xf(6);
  xf << 4.5, 2.0 * pi / 3.0, pi / 4.0, 0.0, 0.0, 0.0;
  ocp.addTerminalConstraint(std::make_unique<octane::StateBounds>("final state", xf, xf, 3));
  // Minimum time is the whole objective (final_time_weight); the OCP still wants a cost term.
  ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("none", 6, Matrix::Zero(3, 3)));
  MultipleShootingSettings settings;
  settings.free_final_time = true;
  settings.min_final_time = 0.1;
  settings.max_final_time = 50.0;
  settings.initial_final_time = 1.0;
  MultipleShootingNlp nlp(ocp, settings);
  Vector x0(6);
  x0 << 4.5, 0.0, pi / 4.0, 0.0, 0.0, 0.0;
  nlp.setInitialState(x0);
  // COPS's initial estimate: theta = 2 pi / 3 tau^2, everything else at its boundary value.
  Matrix X = x0.replicate(1, N + 1);
  for (int k = 0; k <= N; ++k) {
    const double tau = static_cast<double>(k) / N;
    X(1, k) = 2.0 * pi / 3.0 * tau * tau;
  }
  nlp.setInitialTrajectory(X, Matrix::Zero(3, N), 1.0);
  octane::solvers::IpoptSolver ipopt;
  const auto r = ipopt.solve(nlp);
  EXPECT_EQ(r.status, SolveStatus::Success) << "N = " << N << ": " << r.solver_status;
  std::cout << "[" << model.name() << "] N = " << N << ": " << r.iterations << " iterations, "
            << r.timing.total << " s (integration " << r.timing.integration << " s)\n";
  if (iterations != nullptr) *iterations = r.iterations;
  return r.objective;
}

TEST(MultipleShootingValidation, RobotArmMinimumTime) {
  constexpr double kPublished = 9.14138;  // COPS 3.0, nh = 200
  const double t50 = solveRobotArm(50);
  const double t200 = solveRobotArm(200);
  EXPECT_NEAR(t200, kPublished, 1e-3 * kPublished) << "t_f(50) = " << t50;
  EXPECT_LE(std::abs(t200 - kPublished), std::abs(t50 - kPublished) + 1e-6);
  std::cout.precision(8);
  std::cout << "[robot arm] t_f(N=50) = " << t50 << ", t_f(N=200) = " << t200 << "\n";
}

TEST(MultipleShootingValidation, ModelsPassTheDerivativeCheck) {
  GoddardRocket goddard;
  const auto a = octane::checkDerivatives(goddard, Eigen::Vector3d(1.01, 0.1, 0.8),
                                          Vector::Constant(1, 2.0), Vector());
  EXPECT_TRUE(a.passed) << a.worst;
  RobotArm arm;
  Vector x(6);
  x << 4.0, 0.3, 0.9, 0.1, -0.2, 0.3;
  const auto b = octane::checkDerivatives(arm, x, Eigen::Vector3d(0.5, -0.3, 0.8), Vector());
  EXPECT_TRUE(b.passed) << b.worst;
}

}  // namespace
