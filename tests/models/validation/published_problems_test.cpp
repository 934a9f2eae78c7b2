// Five problems with exactly known optima (published_problems.hpp, docs/published_problems.md),
// each exercising one feature of the problem API: a free final time with a running cost, an
// integral constraint, a path state constraint, a Mayer objective, a nonlinear running cost.
//
// Each is solved on two grids; the test checks the optimum's error on the finer one against the
// tolerance below and that the error falls as the observed order predicts, so discretisation
// error is told from solver error. The convergence tables of docs/published_problems.md come
// from the disabled test at the end:
//
//   build/tests/models/validation/test_published_problems --gtest_also_run_disabled_tests
//       --gtest_filter='*ConvergenceTable*'   (one line)
#include "published_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

namespace {

using MakeProblem = std::function<published::Problem(int)>;

struct Case {
  const char* name;
  MakeProblem make;
  int N;             // the finer grid of the test (the coarser is N / 2)
  double tolerance;  // on |J_N - J*|, from the convergence table with a margin of about 2
  double min_ratio;  // e_{N/2} / e_N at least this (2^order with a margin)
};

std::vector<Case> cases() {
  return {
      // Measured at N = 40 (docs/published_problems.md): 5.1e-4, 5.2e-5, 5.5e-3, 2.0e-4,
      // 2.6e-5; every observed order is 2 (error ratio 4 per halving), 3 leaves a margin.
      {"RestToRestFreeTime", published::restToRestFreeTime, 40, 1e-3, 3.0},
      {"DidoIsoperimetric", published::didoIsoperimetric, 40, 1e-4, 3.0},
      {"BrysonStateConstrained", published::brysonStateConstrained, 40, 1.1e-2, 3.0},
      {"Brachistochrone", published::brachistochrone, 40, 4e-4, 3.0},
      {"MinimalSurface", published::minimalSurface, 40, 5e-5, 3.0},
  };
}

class PublishedProblem : public ::testing::TestWithParam<Case> {};

TEST_P(PublishedProblem, OptimumWithinToleranceAndConvergesInN) {
  const Case& c = GetParam();
  auto fine = c.make(c.N);
  auto coarse = c.make(c.N / 2);
  const auto s_fine = published::solve(fine);
  const auto s_coarse = published::solve(coarse);
  ASSERT_EQ(s_fine.result.status, octane::SolveStatus::Success) << s_fine.result.solver_status;
  ASSERT_EQ(s_coarse.result.status, octane::SolveStatus::Success) << s_coarse.result.solver_status;
  const double e_fine = std::abs(s_fine.objective - fine.optimum);
  const double e_coarse = std::abs(s_coarse.objective - coarse.optimum);
  EXPECT_LT(e_fine, c.tolerance) << c.name << ": J_N = " << s_fine.objective
                                 << ", J* = " << fine.optimum;
  EXPECT_GT(e_coarse / e_fine, c.min_ratio)
      << c.name << ": errors " << e_coarse << " (N = " << c.N / 2 << "), " << e_fine
      << " (N = " << c.N << ")";
}

INSTANTIATE_TEST_SUITE_P(Published, PublishedProblem, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return std::string(info.param.name); });

// The optimal final times of the free-time problems, too: T* = sqrt(6) and T* = pi.
TEST(PublishedProblems, FreeFinalTimesConverge) {
  auto rest = published::restToRestFreeTime(40);
  EXPECT_NEAR(published::solve(rest).final_time, std::sqrt(6.0), 5e-3);
  auto bead = published::brachistochrone(40);
  EXPECT_NEAR(published::solve(bead).final_time, std::numbers::pi, 4e-4);
}

// A running cost that is not scaled by the interval length gives another problem: summing
// 1 + u^2 over the nodes instead of integrating would make the objective about N / T times
// larger. The optimum here matches the integral's, not the sum's.
TEST(PublishedProblems, RunningCostIsScaledByTheIntervalLength) {
  for (int N : {20, 40}) {
    auto p = published::restToRestFreeTime(N);
    const auto s = published::solve(p);
    ASSERT_EQ(s.result.status, octane::SolveStatus::Success);
    EXPECT_NEAR(s.objective, p.optimum, 1e-2) << "N = " << N;
  }
}

// Disabled: not a check but the generator of docs/published_problems.md's convergence tables
// (it prints them; run with --gtest_also_run_disabled_tests). The order is asserted above.
TEST(PublishedProblems, DISABLED_ConvergenceTable) {
  for (const Case& c : cases()) {
    std::printf("\n%s\n%6s %20s %12s %8s %6s\n", c.name, "N", "J_N", "|J_N - J*|", "order", "iter");
    double previous = 0.0;
    for (int N : {10, 20, 40, 80, 160}) {
      auto p = c.make(N);
      const auto s = published::solve(p);
      const double e = std::abs(s.objective - p.optimum);
      if (previous > 0.0) {
        std::printf("%6d %20.12f %12.3e %8.2f %6d%s\n", N, s.objective, e, std::log2(previous / e),
                    s.result.iterations,
                    s.result.status == octane::SolveStatus::Success ? "" : "  (not converged)");
      } else {
        std::printf("%6d %20.12f %12.3e %8s %6d%s\n", N, s.objective, e, "", s.result.iterations,
                    s.result.status == octane::SolveStatus::Success ? "" : "  (not converged)");
      }
      previous = e;
    }
    std::printf("J* = %.12f\n", c.make(10).optimum);
  }
}

}  // namespace
