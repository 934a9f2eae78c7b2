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
#include "octane/models/validation_problems.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;
using octane::formulations::MultipleShootingNlp;
using octane::formulations::MultipleShootingSettings;

constexpr double kInf = std::numeric_limits<double>::infinity();

using octane::testing::messageOf;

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

// CVODES at tight tolerances: its sensitivities are those of the true flow, so the NLP's values,
// Jacobian and Hessian agree with central differences to the integrator's accuracy (a larger
// difference step than the default keeps the integration error out of the quotient).
MultipleShootingSettings cvodesSettings(bool free_time) {
  MultipleShootingSettings settings;
  settings.integrator = octane::formulations::ShootingIntegrator::Cvodes;
  settings.free_final_time = free_time;
  settings.initial_final_time = 0.9;
  settings.cvodes.rtol = 1e-12;
  settings.cvodes.atol = 1e-12;
  settings.cvodes.method = octane::solvers::CvodeMethod::Adams;
  return settings;
}

TEST(MultipleShootingNlp, CvodesJacobianAndHessianMatchFiniteDifferences) {
  for (bool free_time : {false, true}) {
    CartPoleSetup s;
    MultipleShootingNlp nlp(s.ocp, cvodesSettings(free_time));
    Eigen::VectorXd z = 0.5 * Vector::Random(nlp.n());
    if (free_time) z[nlp.finalTimeIndex()] = 0.9;
    const Vector lambda = Vector::Random(nlp.m());
    octane::FiniteDifferenceSettings fd;
    fd.relative_step = 1e-4;
    fd.tolerance = 1e-4;
    const auto check = octane::checkDerivatives(nlp, z, lambda, fd);
    EXPECT_TRUE(check.passed) << (free_time ? "free time: " : "fixed time: ") << check.worst;
    EXPECT_LT(check.max_error, 1e-4);
  }
}

// constraint_curvature = false (Gauss-Newton): the declared Hessian is the cost blocks alone. It
// ignores the multipliers and equals the full finite-difference Hessian at lambda = 0 (where the
// constraints' curvature terms vanish), for both integrators and free final time.
TEST(MultipleShootingNlp, GaussNewtonHessianIsTheCostBlocksAlone) {
  for (bool free_time : {false, true}) {
    for (bool cvodes : {false, true}) {
      CartPoleSetup s;
      MultipleShootingSettings full = cvodes ? cvodesSettings(free_time) : MultipleShootingSettings{};
      full.free_final_time = free_time;
      full.initial_final_time = 0.9;
      MultipleShootingSettings gn = full;
      gn.constraint_curvature = false;
      MultipleShootingNlp a(s.ocp, full), b(s.ocp, gn);
      ASSERT_TRUE(b.hasExactHessian());
      ASSERT_EQ(a.hessianPattern().nnz(), b.hessianPattern().nnz());
      Vector z = 0.5 * Vector::Random(a.n());
      if (free_time) z[a.finalTimeIndex()] = 0.9;
      const Vector lambda = Vector::Random(a.m());
      const Vector zero = Vector::Zero(a.m());
      const int nnz = a.hessianPattern().nnz();
      Vector h_full0(nnz), h_full(nnz), h_gn(nnz), h_gn0(nnz);
      a.hessianValues(z, 0.7, zero, h_full0);
      a.hessianValues(z, 0.7, lambda, h_full);
      b.hessianValues(z, 0.7, lambda, h_gn);
      b.hessianValues(z, 0.7, zero, h_gn0);
      const std::string what = std::string(free_time ? "free" : "fixed") + " time, " +
                               (cvodes ? "CVODES" : "RK4");
      EXPECT_LE((h_gn - h_gn0).cwiseAbs().maxCoeff(), 0.0) << what;
      EXPECT_LE((h_gn - h_full0).cwiseAbs().maxCoeff(), 1e-12 * (1 + h_full0.cwiseAbs().maxCoeff()))
          << what;
      EXPECT_GT((h_full - h_gn).cwiseAbs().maxCoeff(), 1e-3) << what;  // the curvature is there
    }
  }
}

TEST(MultipleShootingNlp, CvodesEvaluationsDoNotAllocate) {
  CartPoleSetup s;
  MultipleShootingNlp nlp(s.ocp, cvodesSettings(true));
  Vector z = 0.5 * Vector::Random(nlp.n());
  z[nlp.finalTimeIndex()] = 1.0;
  Vector grad(nlp.n()), g(nlp.m()), jac(nlp.jacobianPattern().nnz());
  Vector hess(nlp.hessianPattern().nnz()), lambda = Vector::Random(nlp.m());
  nlp.objective(z);
  nlp.constraints(z, g);
  nlp.jacobianValues(z, jac);
  nlp.hessianValues(z, 1.0, lambda, hess);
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

TEST(MultipleShootingNlp, RejectsBadCvodesSettings) {
  CartPoleSetup s;
  MultipleShootingSettings bad = cvodesSettings(false);
  bad.cvodes.rtol = -1.0;
  EXPECT_NE(messageOf([&] { MultipleShootingNlp nlp(s.ocp, bad); }).find("rtol"),
            std::string::npos);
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

// --- COPS validation problems (octane/models/validation_problems.hpp) --------------------------
// Solves a validation problem by multiple shooting with Ipopt; returns h_f or t_f.
double solveValidation(const octane::models::ValidationProblem& problem,
                       const MultipleShootingSettings& base = MultipleShootingSettings{},
                       double tolerance = 1e-8) {
  MultipleShootingSettings settings = base;
  settings.free_final_time = true;
  settings.final_time_weight = problem.final_time_weight;
  settings.min_final_time = problem.min_final_time;
  settings.max_final_time = problem.max_final_time;
  settings.initial_final_time = problem.T_guess;
  MultipleShootingNlp nlp(*problem.ocp, settings);
  nlp.setInitialState(problem.x0);
  nlp.setInitialTrajectory(problem.X_guess, problem.U_guess, problem.T_guess);
  octane::solvers::IpoptSettings ipopt_settings;
  ipopt_settings.tolerance = tolerance;
  octane::solvers::IpoptSolver ipopt(ipopt_settings);
  const auto r = ipopt.solve(nlp);
  const int N = nlp.horizon();
  EXPECT_EQ(r.status, SolveStatus::Success) << "N = " << N << ": " << r.solver_status;
  std::cout << "[" << problem.model->name() << "] N = " << N << ": " << r.iterations
            << " iterations, " << r.timing.total << " s (integration " << r.timing.integration
            << " s)\n";
  return problem.reportedValue(r.objective, nlp.finalTime(r.x));
}

double solveGoddard(int N, const MultipleShootingSettings& base = MultipleShootingSettings{}) {
  return solveValidation(octane::models::goddardRocketProblem(N), base);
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

// The same transcription with CVODES per interval: RK4 with 4 substeps is accurate to ~1e-8 at
// N = 50 here, CVODES to its tolerance, so both optima agree far below the discretisation error.
TEST(MultipleShootingValidation, GoddardCvodesAgreesWithRk4) {
  MultipleShootingSettings rk4;
  rk4.substeps = 4;
  MultipleShootingSettings cvodes;
  cvodes.integrator = octane::formulations::ShootingIntegrator::Cvodes;
  cvodes.cvodes.rtol = 1e-10;
  cvodes.cvodes.atol = 1e-12;
  cvodes.cvodes.method = octane::solvers::CvodeMethod::Adams;
  const double h_rk4 = solveGoddard(50, rk4);
  const double h_cvodes = solveGoddard(50, cvodes);
  std::cout.precision(10);
  std::cout << "[goddard N=50] h_f RK4x4 = " << h_rk4 << ", CVODES = " << h_cvodes << "\n";
  EXPECT_NEAR(h_cvodes, h_rk4, 1e-6 * h_rk4);
}

// --- COPS robot arm: minimum time --------------------------------------------------------------
double solveRobotArm(int N) {
  return solveValidation(octane::models::robotArmProblem(N), MultipleShootingSettings{}, 1e-8);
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

}  // namespace
