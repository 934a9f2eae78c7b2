#include "octane/solvers/ipopt/ipopt_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "nlp_test_problems.hpp"
#include "octane/core/error.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::SolveStatus;
using octane::Vector;
using octane::solvers::IpoptHessian;
using octane::solvers::IpoptSettings;
using octane::solvers::IpoptSolver;

using octane::testing::messageOf;

TEST(IpoptSolver, SolvesHs071ToThePublishedOptimum) {
  octane::testing::Hs071 problem;
  IpoptSolver solver;
  const octane::NlpResult r = solver.solve(problem);
  EXPECT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_EQ(r.solver_status, "Solve_Succeeded");
  EXPECT_NEAR(r.objective, octane::testing::Hs071::kOptimum, 1e-6);
  EXPECT_LT((r.x - octane::testing::Hs071::solution()).norm(), 1e-6);
  // Ipopt relaxes bounds by bound_relax_factor = 1e-8 (relative): 25 * 1e-8 is what remains.
  EXPECT_LT(r.constraint_violation, 1e-6) << r.worst_violation;
  EXPECT_TRUE(r.has_multipliers);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.evaluations.hessian_evaluations, 0);  // Automatic: the exact Hessian was used
  // KKT stationarity with the returned multipliers (Ipopt's sign convention, nlp.hpp).
  Vector grad(4), jac(8);
  problem.gradient(r.x, grad);
  problem.jacobianValues(r.x, jac);
  Vector stationarity = grad - r.z_lower + r.z_upper;
  for (int k = 0; k < 8; ++k) {
    stationarity[problem.jacobianPattern().cols[k]] +=
        jac[k] * r.lambda[problem.jacobianPattern().rows[k]];
  }
  EXPECT_LT(stationarity.norm(), 1e-6);
  EXPECT_NEAR(r.timing.total,
              r.timing.function_evaluations + r.timing.derivatives + r.timing.solver, 1e-9);
}

TEST(IpoptSolver, ExactAndLimitedMemoryHessiansReachTheSameOptimum) {
  octane::testing::Hs071 exact_problem(true);
  octane::testing::Hs071 no_hessian(false);
  IpoptSolver exact;
  IpoptSettings lm_settings;
  lm_settings.hessian = IpoptHessian::LimitedMemory;
  IpoptSolver lm(lm_settings);
  IpoptSolver automatic;  // falls back to limited memory for a problem without a Hessian
  const auto a = exact.solve(exact_problem);
  const auto b = lm.solve(exact_problem);
  const auto c = automatic.solve(no_hessian);
  ASSERT_EQ(a.status, SolveStatus::Success);
  ASSERT_EQ(b.status, SolveStatus::Success) << b.solver_status;
  ASSERT_EQ(c.status, SolveStatus::Success) << c.solver_status;
  EXPECT_EQ(b.evaluations.hessian_evaluations, 0);
  EXPECT_EQ(c.evaluations.hessian_evaluations, 0);
  EXPECT_NEAR(a.objective, b.objective, 1e-6);
  EXPECT_LT((a.x - b.x).norm(), 1e-5);
  EXPECT_LT((a.x - c.x).norm(), 1e-5);
  IpoptSettings require_exact;
  require_exact.hessian = IpoptHessian::Exact;
  IpoptSolver strict(require_exact);
  EXPECT_NE(messageOf([&] { strict.solve(no_hessian); }).find("declares no Hessian"),
            std::string::npos);
}

TEST(IpoptSolver, FindsTheAnalyticOptimumWithActiveBoundAndMultipliers) {
  octane::testing::ActiveBoundProblem problem;
  IpoptSolver solver;
  const auto r = solver.solve(problem);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_NEAR(r.x[0], 1.0, 1e-7);
  EXPECT_NEAR(r.x[1], 1.5, 1e-7);
  EXPECT_NEAR(r.objective, 4.25, 1e-7);
  EXPECT_NEAR(r.lambda[0], 1.0, 1e-6);
  EXPECT_NEAR(r.z_upper[0], 3.0, 1e-6);
  EXPECT_NEAR(r.z_lower[1], 0.0, 1e-6);
}

TEST(IpoptSolver, ReportsIterationLimitAndInfeasibility) {
  octane::testing::Hs071 hs071;
  IpoptSettings one_iteration;
  one_iteration.max_iterations = 1;
  IpoptSolver limited(one_iteration);
  const auto r = limited.solve(hs071);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations);
  EXPECT_EQ(r.solver_status, "Maximum_Iterations_Exceeded");
  EXPECT_EQ(r.iterations, 1);

  octane::testing::InfeasibleProblem infeasible;
  IpoptSolver solver;
  const auto s = solver.solve(infeasible);
  EXPECT_EQ(s.status, SolveStatus::Infeasible) << s.solver_status;
  EXPECT_EQ(s.solver_status, "Infeasible_Problem_Detected");
  EXPECT_GT(s.constraint_violation, 0.1);
  EXPECT_FALSE(s.worst_violation.empty());
}

TEST(IpoptSolver, WarmStartFromASolutionConvergesInFewIterations) {
  octane::testing::Hs071 problem;
  IpoptSolver cold;
  octane::NlpResult previous = cold.solve(problem);
  ASSERT_EQ(previous.status, SolveStatus::Success);
  IpoptSettings warm_settings;
  warm_settings.warm_start = true;
  warm_settings.mu_init = 1e-6;
  IpoptSolver warm(warm_settings);
  problem.setInitialGuess(previous.x);
  octane::NlpResult r = previous;
  warm.solve(problem, r);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_LT(r.iterations, previous.iterations / 2);
  EXPECT_NEAR(r.objective, octane::testing::Hs071::kOptimum, 1e-6);
}

TEST(IpoptSolver, RejectsBadSettingsAndHandsBackProblemExceptions) {
  IpoptSettings bad;
  bad.tolerance = -1.0;
  EXPECT_NE(messageOf([&] { IpoptSolver s(bad); }).find("IpoptSettings.tolerance"),
            std::string::npos);
  bad = IpoptSettings{};
  bad.linear_solver = "ma57";
  EXPECT_NE(messageOf([&] { IpoptSolver s(bad); }).find("\"mumps\""), std::string::npos);
  bad = IpoptSettings{};
  bad.max_iterations = -3;
  EXPECT_NE(messageOf([&] { bad.validate(); }).find("max_iterations"), std::string::npos);

  octane::testing::ThrowingProblem throwing;
  IpoptSolver solver;
  EXPECT_NE(messageOf([&] { solver.solve(throwing); }).find("failed on purpose"),
            std::string::npos);
}

// makeIpoptMpcSolvers: the cold solver with tol = constr_viol_tol = tolerance and the iteration
// limit, the warm one the same plus warm_start and mu_init; bad values name the field.
TEST(IpoptSolver, MpcSolversCarryTheGivenSettings) {
  auto solvers = octane::solvers::makeIpoptMpcSolvers(1e-7, 50, 1e-5);
  const auto* cold = dynamic_cast<const IpoptSolver*>(solvers.cold.get());
  const auto* warm = dynamic_cast<const IpoptSolver*>(solvers.warm.get());
  ASSERT_NE(cold, nullptr);
  ASSERT_NE(warm, nullptr);
  EXPECT_EQ(cold->settings().tolerance, 1e-7);
  EXPECT_EQ(cold->settings().constraint_tolerance, 1e-7);
  EXPECT_EQ(cold->settings().max_iterations, 50);
  EXPECT_FALSE(cold->settings().warm_start);
  EXPECT_EQ(warm->settings().tolerance, 1e-7);
  EXPECT_EQ(warm->settings().max_iterations, 50);
  EXPECT_TRUE(warm->settings().warm_start);
  EXPECT_EQ(warm->settings().mu_init, 1e-5);
  EXPECT_NE(messageOf([] {
              (void)octane::solvers::makeIpoptMpcSolvers(1e-6, 200, -1.0);
            }).find("IpoptSettings.mu_init"),
            std::string::npos);
}

// Any Ipopt option passes through, checked by name and type against Ipopt's registry.
TEST(IpoptSolver, PassesThroughAnyOptionAndNamesAnUnknownOne) {
  using octane::solvers::IpoptOption;
  octane::testing::Hs071 problem;
  {
    IpoptSettings s;
    s.options = {
        {"max_iter", 2L}, {"nlp_scaling_method", std::string("none")}, {"bound_push", 1e-3}};
    const auto r = IpoptSolver(s).solve(problem);
    EXPECT_EQ(r.status, SolveStatus::MaxIterations) << r.solver_status;  // max_iter overrides
    EXPECT_EQ(r.iterations, 2);
  }
  {
    IpoptSettings s;
    s.options = {{"max_iter", std::string("3")}, {"mu_strategy", std::string("adaptive")}};
    EXPECT_EQ(IpoptSolver(s).solve(problem).iterations, 3);  // a string parsed as the integer
  }
  auto message = [](IpoptOption o) {
    IpoptSettings s;
    s.options = {std::move(o)};
    return messageOf([&] { IpoptSolver solver(s); });
  };
  const std::string unknown = message({"tol_typo", 1e-9});
  EXPECT_NE(unknown.find("'tol_typo'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("no option of that name"), std::string::npos) << unknown;
  const std::string type = message({"max_iter", std::string("many")});
  EXPECT_NE(type.find("'max_iter': expected an integer, got \"many\""), std::string::npos) << type;
  const std::string fraction = message({"max_iter", 2.5});
  EXPECT_NE(fraction.find("expected an integer, got 2.5"), std::string::npos) << fraction;
  const std::string value = message({"mu_strategy", std::string("fancy")});
  EXPECT_NE(value.find("'mu_strategy': Ipopt rejected the value \"fancy\""), std::string::npos)
      << value;
  const std::string range = message({"tol", -1.0});
  EXPECT_NE(range.find("'tol'"), std::string::npos) << range;
  EXPECT_EQ(octane::solvers::ipoptOptionType("mu_init"), octane::solvers::IpoptOptionType::Number);
  EXPECT_EQ(octane::solvers::ipoptOptionType("max_iter"),
            octane::solvers::IpoptOptionType::Integer);
  const auto names = octane::solvers::ipoptOptionNames();
  EXPECT_GT(names.size(), 100u);
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}

// An options file is read only when named, and must exist.
TEST(IpoptSolver, ReadsAnOptionsFileOnlyWhenNamed) {
  octane::testing::Hs071 problem;
  const auto file = std::filesystem::temp_directory_path() / "octane_ipopt_options_test.opt";
  {
    std::ofstream out(file);
    out << "max_iter 1\n";
  }
  IpoptSettings s;
  s.options_file = file.string();
  const auto r = IpoptSolver(s).solve(problem);
  EXPECT_EQ(r.status, SolveStatus::MaxIterations) << r.solver_status;
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(IpoptSolver().solve(problem).status, SolveStatus::Success);  // no file by default
  std::filesystem::remove(file);
  const std::string missing = messageOf([&] { IpoptSolver solver(s); });
  EXPECT_NE(missing.find("IpoptSettings.options_file"), std::string::npos) << missing;
  EXPECT_NE(missing.find("octane_ipopt_options_test.opt"), std::string::npos) << missing;
}

}  // namespace
