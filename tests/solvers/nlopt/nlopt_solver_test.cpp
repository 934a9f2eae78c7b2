#include "octane/solvers/nlopt/nlopt_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <string>

#include "../ipopt/nlp_test_problems.hpp"
#include "octane/core/error.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::SolveStatus;
using octane::Vector;
using octane::solvers::NloptAlgorithm;
using octane::solvers::NloptSettings;
using octane::solvers::NloptSolver;

using octane::testing::messageOf;

TEST(NloptSolver, SlsqpAndIpoptReachTheSameHs071Optimum) {
  octane::testing::Hs071 problem;
  NloptSolver slsqp;
  octane::solvers::IpoptSolver ipopt;
  const auto a = slsqp.solve(problem);
  const auto b = ipopt.solve(problem);
  ASSERT_EQ(a.status, SolveStatus::Success) << a.solver_status;
  ASSERT_EQ(b.status, SolveStatus::Success) << b.solver_status;
  EXPECT_NEAR(a.objective, octane::testing::Hs071::kOptimum, 1e-6);
  EXPECT_NEAR(a.objective, b.objective, 1e-6);
  EXPECT_LT((a.x - b.x).norm(), 1e-5);
  EXPECT_LT(a.constraint_violation, 1e-8) << a.worst_violation;
  // The least-squares multiplier estimate agrees with Ipopt's multipliers.
  ASSERT_TRUE(a.has_multipliers);
  EXPECT_LT((a.lambda - b.lambda).norm(), 1e-4)
      << a.lambda.transpose() << " vs " << b.lambda.transpose();
  EXPECT_LT((a.z_lower - b.z_lower).norm(), 1e-4);
  EXPECT_GT(a.iterations, 0);
  EXPECT_GT(a.evaluations.gradient_evaluations, 0);
}

TEST(NloptSolver, SlsqpFindsTheAnalyticOptimumWithActiveBound) {
  octane::testing::ActiveBoundProblem problem;
  NloptSolver slsqp;
  const auto r = slsqp.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_NEAR(r.x[0], 1.0, 1e-8);
  EXPECT_NEAR(r.x[1], 1.5, 1e-8);
  EXPECT_NEAR(r.objective, 4.25, 1e-8);
  EXPECT_NEAR(r.lambda[0], 1.0, 1e-6);
  EXPECT_NEAR(r.z_upper[0], 3.0, 1e-6);
}

TEST(NloptSolver, CobylaSolvesWithoutDerivatives) {
  NloptSettings settings;
  settings.algorithm = NloptAlgorithm::Cobyla;
  settings.max_evaluations = 20000;
  settings.initial_step = 0.1;
  settings.relative_x_tolerance = 1e-8;  // COBYLA's linear models stall long before 1e-10
  NloptSolver cobyla(settings);
  octane::testing::ActiveBoundProblem problem;
  const auto r = cobyla.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_NEAR(r.objective, 4.25, 1e-6);
  EXPECT_EQ(r.evaluations.gradient_evaluations, 0);
  EXPECT_EQ(r.evaluations.jacobian_evaluations, 0);
  octane::testing::BoxQuadratic box;
  const auto s = cobyla.solve(box);
  EXPECT_EQ(s.status, SolveStatus::Success) << s.solver_status;
  EXPECT_LT((s.x - octane::testing::BoxQuadratic::solution()).norm(), 1e-6);
  EXPECT_EQ(s.evaluations.gradient_evaluations, 0);
}

TEST(NloptSolver, ReportsEvaluationLimitAndInfeasibility) {
  NloptSettings few;
  few.max_evaluations = 2;
  NloptSolver limited(few);
  octane::testing::Hs071 hs071;
  const auto r = limited.solve(hs071);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations) << r.solver_status;
  EXPECT_EQ(r.solver_status.rfind("NLOPT_MAXEVAL_REACHED", 0), 0u) << r.solver_status;

  octane::testing::InfeasibleProblem infeasible;
  NloptSolver slsqp;
  const auto s = slsqp.solve(infeasible);
  EXPECT_EQ(s.status, SolveStatus::Infeasible) << s.solver_status;
  EXPECT_NE(s.solver_status.find("final iterate infeasible"), std::string::npos) << s.solver_status;
  EXPECT_GT(s.constraint_violation, 0.1);
  EXPECT_FALSE(s.has_multipliers);
}

TEST(NloptSolver, RejectsBadSettingsAndHandsBackProblemExceptions) {
  NloptSettings bad;
  bad.max_evaluations = 0;
  EXPECT_NE(messageOf([&] { NloptSolver s(bad); }).find("NloptSettings.max_evaluations"),
            std::string::npos);
  bad = NloptSettings{};
  bad.feasibility_tolerance = 0.0;
  EXPECT_NE(messageOf([&] { bad.validate(); }).find("feasibility_tolerance"), std::string::npos);
  octane::testing::ThrowingProblem throwing;
  NloptSolver solver;
  EXPECT_NE(messageOf([&] { solver.solve(throwing); }).find("failed on purpose"),
            std::string::npos);
}

// Any NLopt algorithm by name, and NLopt's stopping rules.
TEST(NloptSolver, AnyAlgorithmByNameAndStoppingRules) {
  octane::testing::Hs071 problem;
  NloptSettings s;
  s.algorithm_name = "LD_MMA";  // inequality constraints only: Hs071 has an equality
  const std::string refused = messageOf([&] { NloptSolver(s).solve(problem); });
  EXPECT_NE(refused.find("equality constraints"), std::string::npos) << refused;
  s.algorithm_name = "LD_SLSQP";
  s.stop_value = 18.0;  // above the optimum 17.014: stops early
  const auto r = NloptSolver(s).solve(problem);
  EXPECT_EQ(r.solver_status.rfind("NLOPT_STOPVAL_REACHED", 0), 0u) << r.solver_status;
  s.stop_value = -std::numeric_limits<double>::infinity();
  s.absolute_f_tolerance = 1e-12;
  s.absolute_x_tolerance = 1e-12;
  const auto full = NloptSolver(s).solve(problem);
  EXPECT_EQ(full.status, SolveStatus::Success) << full.solver_status;
  EXPECT_NEAR(full.objective, octane::testing::Hs071::kOptimum, 1e-6);
  s.algorithm_name = "LD_SLSQPP";
  const std::string unknown = messageOf([&] { NloptSolver solver(s); });
  EXPECT_NE(unknown.find("NloptSettings.algorithm_name: NLopt has no algorithm 'LD_SLSQPP'"),
            std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("LN_COBYLA"), std::string::npos) << unknown;
  const auto names = octane::solvers::nloptAlgorithmNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "LD_CCSAQ"), names.end());
}

}  // namespace
