#include "octane/formulations/allocation/allocation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/LU>

#include "octane/core/error.hpp"
#include "octane/core/nlp.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/dense_qp_nlp.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
using octane::formulations::AllocationStatus;
using octane::formulations::BoxAllocation;
using octane::formulations::WeightedMinimumNormAllocation;

constexpr int kN = 32;  // S = (Q_L, Q_R, M_L, M_R, tau_L, tau_R)
constexpr int kM = 26;  // 20 robot dynamics + 6 load dynamics

struct Problem {
  Matrix E;
  Vector e;
  Matrix H;
  Vector g;
};

Problem randomProblem(std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> N(0.0, 1.0);
  Problem p;
  p.E = Matrix::NullaryExpr(kM, kN, [&] { return N(rng); });
  p.e = Vector::NullaryExpr(kM, [&] { return scale * N(rng); });
  Matrix A = Matrix::NullaryExpr(kN, kN, [&] { return N(rng); });
  p.H = A * A.transpose() / kN + Matrix::Identity(kN, kN);
  p.g = Vector::NullaryExpr(kN, [&] { return N(rng); });
  return p;
}

// Reference: the full KKT system [H E^T; E 0] by full-pivoting LU.
Vector kktSolution(const Problem& p, bool with_g, Vector* lambda = nullptr) {
  Matrix K = Matrix::Zero(kN + kM, kN + kM);
  K.topLeftCorner(kN, kN) = p.H;
  K.topRightCorner(kN, kM) = -p.E.transpose();
  K.bottomLeftCorner(kM, kN) = p.E;
  Vector rhs(kN + kM);
  rhs.head(kN) = with_g ? Vector(-p.g) : Vector::Zero(kN);
  rhs.tail(kM) = p.e;
  const Vector sol = Eigen::FullPivLU<Matrix>(K).solve(rhs);
  if (lambda) *lambda = sol.tail(kM);
  return sol.head(kN);
}

std::vector<std::string> paperNames() {
  return octane::formulations::paperAllocationVariableNames();
}

TEST(AllocationNames, PaperOrderOfS) {
  const auto names = paperNames();
  ASSERT_EQ(names.size(), 32u);
  EXPECT_EQ(names[0], "Q_L N_x");
  EXPECT_EQ(names[11], "Q_R F_z");
  EXPECT_EQ(names[14], "M_L M_z");
  EXPECT_EQ(names[18], "tau_L joint 1");
  EXPECT_EQ(names[27], "tau_R joint 3");
  EXPECT_THROW(octane::formulations::paperAllocationVariableNames(0), octane::Error);
}

TEST(WeightedMinimumNormAllocation, SolvesTheKktSystem) {
  std::mt19937 rng(11);
  WeightedMinimumNormAllocation oca(kN, kM);
  for (int trial = 0; trial < 20; ++trial) {
    const Problem p = randomProblem(rng, 100.0);
    ASSERT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::Success);
    Vector lambda_ref;
    const Vector S_ref = kktSolution(p, false, &lambda_ref);
    EXPECT_LT((oca.solution() - S_ref).cwiseAbs().maxCoeff(), 1e-10 * (1 + S_ref.norm()));
    EXPECT_LT((oca.multipliers() - lambda_ref).cwiseAbs().maxCoeff(),
              1e-9 * (1 + lambda_ref.norm()));
    EXPECT_LT((p.E * oca.solution() - p.e).norm(), 1e-9);
    EXPECT_LT(oca.residual(), 1e-9);
    EXPECT_EQ(oca.rank(), kM);
    ASSERT_EQ(oca.solve(p.E, p.e, p.H, p.g), AllocationStatus::Success);
    const Vector S_ref_g = kktSolution(p, true);
    EXPECT_LT((oca.solution() - S_ref_g).cwiseAbs().maxCoeff(), 1e-10 * (1 + S_ref_g.norm()));
  }
}

// The allocation QP for Ipopt (reference solutions).
octane::testing::DenseQpNlp allocationNlp(const Problem& p, const Vector& lb, const Vector& ub) {
  return octane::testing::DenseQpNlp(p.H, Vector::Zero(kN), p.E, p.e, lb, ub);
}

TEST(WeightedMinimumNormAllocation, EqualsIpoptOnTheSameProblem) {
  std::mt19937 rng(12);
  const Problem p = randomProblem(rng, 10.0);
  const Vector inf = Vector::Constant(kN, std::numeric_limits<double>::infinity());
  auto nlp = allocationNlp(p, -inf, inf);
  octane::solvers::IpoptSettings settings;
  settings.tolerance = 1e-12;
  settings.constraint_tolerance = 1e-12;
  octane::solvers::IpoptSolver ipopt(settings);
  const octane::NlpResult result = ipopt.solve(nlp);
  ASSERT_EQ(result.status, octane::SolveStatus::Success) << result.solver_status;
  WeightedMinimumNormAllocation oca(kN, kM);
  ASSERT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::Success);
  EXPECT_LT((oca.solution() - result.x).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(WeightedMinimumNormAllocation, ReportsRankDeficientEByName) {
  std::mt19937 rng(13);
  Problem p = randomProblem(rng);
  p.E.row(17) = 2.0 * p.E.row(5);  // equation 17 repeats equation 5
  p.e(17) = 2.0 * p.e(5);
  WeightedMinimumNormAllocation oca(kN, kM);
  std::vector<std::string> eq_names;
  for (int i = 0; i < kM; ++i) eq_names.push_back("eq" + std::to_string(i));
  oca.names().setEquationNames(eq_names);
  ASSERT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::RankDeficient);
  EXPECT_EQ(oca.rank(), kM - 1);
  EXPECT_TRUE(oca.deficientEquation() == 5 || oca.deficientEquation() == 17);
  const std::string text = oca.describe();
  EXPECT_NE(text.find("'eq" + std::to_string(oca.deficientEquation()) + "'"), std::string::npos)
      << text;
  // Consistent dependent rows: the independent subset is solved, so E S = e still holds.
  EXPECT_LT(oca.residual(), 1e-9);
  p.e(17) += 1.0;  // now inconsistent: the residual shows it
  ASSERT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::RankDeficient);
  EXPECT_GT(oca.residual(), 0.1);
}

TEST(WeightedMinimumNormAllocation, RejectsBadInput) {
  std::mt19937 rng(14);
  Problem p = randomProblem(rng);
  WeightedMinimumNormAllocation oca(kN, kM);
  Matrix H = p.H;
  H(3, 3) = -10.0;
  EXPECT_THROW(oca.solve(p.E, p.e, H), octane::Error);
  EXPECT_THROW(oca.solve(p.E.topRows(10), p.e, p.H), octane::Error);
  Vector e = p.e;
  e(2) = std::nan("");
  EXPECT_THROW(oca.solve(p.E, e, p.H), octane::Error);
  EXPECT_THROW(oca.names().setVariableNames({"a", "b"}), octane::Error);
  EXPECT_THROW(WeightedMinimumNormAllocation(3, 4), octane::Error);
}

TEST(WeightedMinimumNormAllocation, SolveDoesNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  std::mt19937 rng(15);
  Problem p = randomProblem(rng);
  WeightedMinimumNormAllocation oca(kN, kM);
  oca.solve(p.E, p.e, p.H);
  octane::testing::AllocationCounter count;
  for (int i = 0; i < 3; ++i) {
    p.e(0) += 1.0;
    oca.solve(p.E, p.e, p.H);
    oca.solve(p.E, p.e, p.H, p.g);
  }
  p.E.row(3) = p.E.row(4);
  EXPECT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::RankDeficient);
  EXPECT_EQ(count.allocations(), 0);
}

TEST(BoxAllocation, EqualsOcaWhenNoBoundIsActive) {
  std::mt19937 rng(16);
  const Problem p = randomProblem(rng, 10.0);
  WeightedMinimumNormAllocation oca(kN, kM);
  BoxAllocation box(kN, kM);
  ASSERT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::Success);
  const double big = 10.0 * oca.solution().cwiseAbs().maxCoeff();
  ASSERT_EQ(box.solve(p.E, p.e, p.H, Vector::Constant(kN, -big), Vector::Constant(kN, big)),
            AllocationStatus::Success);
  EXPECT_TRUE(box.activeBounds().empty());
  EXPECT_LT((box.solution() - oca.solution()).cwiseAbs().maxCoeff(), 1e-10 * (1 + big));
}

TEST(BoxAllocation, RespectsEveryBoundAndEqualsIpopt) {
  std::mt19937 rng(17);
  Problem p = randomProblem(rng);
  // Feasible by construction: e comes from an S inside the limits |S_i| <= 1. Weights spread
  // over four decades make the unconstrained optimum load the cheap entries beyond the limits.
  std::uniform_real_distribution<double> U(-0.9, 0.9);
  const Vector S_feasible = Vector::NullaryExpr(kN, [&] { return U(rng); });
  p.e = p.E * S_feasible;
  for (int i = 0; i < kN; ++i) p.H(i, i) += std::pow(10.0, -2.0 + 4.0 * i / (kN - 1.0));
  const Vector ub = Vector::Ones(kN);
  const Vector lb = -ub;
  WeightedMinimumNormAllocation oca(kN, kM);
  ASSERT_EQ(oca.solve(p.E, p.e, p.H), AllocationStatus::Success);
  ASSERT_GT(oca.solution().cwiseAbs().maxCoeff(), 1.0);  // OCA alone would break a limit
  auto nlp = allocationNlp(p, lb, ub);
  octane::solvers::IpoptSettings settings;
  settings.tolerance = 1e-12;
  settings.constraint_tolerance = 1e-12;
  octane::solvers::IpoptSolver ipopt(settings);
  const octane::NlpResult result = ipopt.solve(nlp);
  ASSERT_EQ(result.status, octane::SolveStatus::Success) << result.solver_status;
  BoxAllocation box(kN, kM);
  box.names().setVariableNames(paperNames());
  ASSERT_EQ(box.solve(p.E, p.e, p.H, lb, ub), AllocationStatus::Success)
      << box.describe() << "; Ipopt: " << result.solver_status;
  EXPECT_FALSE(box.activeBounds().empty());
  EXPECT_LE((box.solution() - ub).maxCoeff(), 1e-12);
  EXPECT_GE((box.solution() - lb).minCoeff(), -1e-12);
  EXPECT_LT(box.residual(), 1e-9);
  EXPECT_NE(box.describe().find("active bounds: '"), std::string::npos) << box.describe();
  // Exact KKT point: stationarity with sign-correct bound multipliers on the active bounds.
  const Vector stationarity =
      p.H * box.solution() - p.E.transpose() * box.multipliers() - box.boundMultipliers();
  EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), 1e-10);
  for (const auto& b : box.activeBounds()) {
    const double z = box.boundMultipliers()(b.index);
    EXPECT_GE(b.side == octane::solvers::BoundSide::Lower ? z : -z, 0.0);
  }
  // Ipopt stays strictly inside the bounds (bound_relax_factor), so it agrees to about 1e-8.
  EXPECT_LT((box.solution() - result.x).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(BoxAllocation, ReportsLimitsThatNoAllocationCanMeet) {
  std::mt19937 rng(18);
  const Problem p = randomProblem(rng, 100.0);
  BoxAllocation box(kN, kM);
  box.names().setVariableNames(paperNames());
  // Tiny limits cannot produce the required e.
  EXPECT_EQ(box.solve(p.E, p.e, p.H, Vector::Constant(kN, -1e-3), Vector::Constant(kN, 1e-3)),
            AllocationStatus::Infeasible);
  const std::string text = box.describe();
  EXPECT_NE(text.find("no point meets the bounds and the equalities"), std::string::npos) << text;
  EXPECT_NE(text.find("bound of '"), std::string::npos) << text;
  // Inconsistent equations are named.
  Problem q = p;
  q.E.row(7) = q.E.row(2);
  std::vector<std::string> eq_names(kM, "some equation");
  eq_names[7] = "load torque z";
  box.names().setEquationNames(eq_names);
  const Vector inf = Vector::Constant(kN, std::numeric_limits<double>::infinity());
  EXPECT_EQ(box.solve(q.E, q.e, q.H, -inf, inf), AllocationStatus::Infeasible);
  EXPECT_NE(box.describe().find("'load torque z'"), std::string::npos) << box.describe();
}

TEST(BoxAllocation, FeasibilityVerdictAgreesWithIpopt) {
  // Uniform limits scanned across the feasibility threshold of one random problem: every
  // verdict (and every solution) must agree with Ipopt's.
  std::mt19937 rng(20);
  const Problem p = randomProblem(rng, 10.0);
  octane::solvers::IpoptSettings settings;
  settings.tolerance = 1e-12;
  settings.constraint_tolerance = 1e-12;
  octane::solvers::IpoptSolver ipopt(settings);
  BoxAllocation box(kN, kM);
  int feasible = 0;
  int infeasible = 0;
  for (double limit : {0.5, 1.0, 2.0, 4.0, 8.0}) {
    const Vector ub = Vector::Constant(kN, limit);
    auto nlp = allocationNlp(p, -ub, ub);
    const octane::NlpResult result = ipopt.solve(nlp);
    const AllocationStatus status = box.solve(p.E, p.e, p.H, -ub, ub);
    if (result.status == octane::SolveStatus::Success) {
      ++feasible;
      ASSERT_EQ(status, AllocationStatus::Success) << "limit " << limit << ": " << box.describe();
      // Ours is an exact KKT point; Ipopt relaxes each bound by 1e-8 max(1, |bound|)
      // (bound_relax_factor), which moves its solution by about that times the sensitivity.
      const Vector stationarity =
          p.H * box.solution() - p.E.transpose() * box.multipliers() - box.boundMultipliers();
      EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), 1e-9) << "limit " << limit;
      EXPECT_LT((box.solution() - result.x).cwiseAbs().maxCoeff(), 1e-7 * (1.0 + limit))
          << "limit " << limit;
    } else {
      ++infeasible;
      EXPECT_EQ(result.solver_status, "Infeasible_Problem_Detected");
      EXPECT_EQ(status, AllocationStatus::Infeasible) << "limit " << limit;
    }
  }
  EXPECT_GT(feasible, 0);
  EXPECT_GT(infeasible, 0);
}

TEST(BoxAllocation, SolveDoesNotAllocate) {
  std::mt19937 rng(19);
  Problem p = randomProblem(rng, 10.0);
  BoxAllocation box(kN, kM);
  const Vector lb = Vector::Constant(kN, -2.0);
  const Vector ub = Vector::Constant(kN, 2.0);
  box.solve(p.E, p.e, p.H, lb, ub);
  octane::testing::AllocationCounter count;
  for (int i = 0; i < 3; ++i) {
    p.e(1) += 0.1;
    box.solve(p.E, p.e, p.H, lb, ub);
    box.solve(p.E, p.e, p.H, p.g, lb, ub);
  }
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
