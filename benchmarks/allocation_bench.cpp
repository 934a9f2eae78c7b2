// Cost of the model-independent parts of one OCA control step at the paper's sizes: stage 1 for
// both arms (load reference, attachment points, impedance law, 6 x 10 weighted IK), the OCA
// allocation (32 unknowns, 26 equations) and OCA-box (the same with bounds). Baseline: one
// partial-pivoting LU solve of the full 58 x 58 KKT matrix, the textbook way to do OCA.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/LU>

#include "octane/formulations/allocation/allocation.hpp"
#include "octane/formulations/stage1/impedance.hpp"
#include "octane/experiments/rover/load_reference.hpp"
#include "octane/formulations/stage1/weighted_ik.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
namespace of = octane::formulations;
namespace ox = octane::experiments;

constexpr int kN = 32;
constexpr int kM = 26;

struct Problem {
  Matrix E;
  Vector e;
  Matrix H;
  Vector S_feasible;
};

// Feasible for |S_i| <= 0.5 by construction; diagonal weights over four decades so that the
// unconstrained optimum exceeds the limits on the cheap entries.
Problem makeProblem() {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(-0.45, 0.45);
  Problem p;
  p.E = Matrix::NullaryExpr(kM, kN, [&] { return N(rng); });
  p.S_feasible = Vector::NullaryExpr(kN, [&] { return U(rng); });
  p.e = p.E * p.S_feasible;
  Matrix A = Matrix::NullaryExpr(kN, kN, [&] { return N(rng); });
  p.H = A * A.transpose() / kN + Matrix::Identity(kN, kN);
  for (int i = 0; i < kN; ++i) p.H(i, i) += std::pow(10.0, -2.0 + 4.0 * i / (kN - 1.0));
  return p;
}

void BM_KktLuBaseline(benchmark::State& state) {
  const Problem p = makeProblem();
  Matrix K = Matrix::Zero(kN + kM, kN + kM);
  Vector rhs = Vector::Zero(kN + kM);
  Vector sol(kN + kM);
  Eigen::PartialPivLU<Matrix> lu(kN + kM);
  for (auto _ : state) {
    K.topLeftCorner(kN, kN) = p.H;
    K.topRightCorner(kN, kM) = p.E.transpose();
    K.bottomLeftCorner(kM, kN) = p.E;
    rhs.tail(kM) = p.e;
    lu.compute(K);
    sol = lu.solve(rhs);
    benchmark::DoNotOptimize(sol.data());
  }
}
BENCHMARK(BM_KktLuBaseline);

void BM_Oca(benchmark::State& state) {
  const Problem p = makeProblem();
  of::WeightedMinimumNormAllocation oca(kN, kM);
  for (auto _ : state) {
    oca.solve(p.E, p.e, p.H);
    benchmark::DoNotOptimize(oca.solution().data());
  }
}
BENCHMARK(BM_Oca);

// range(0): limit on |S_i| in units of 0.01 (1000 = no bound active; the problems are feasible
// down to 0.475); range(1): warm start on/off.
void BM_OcaBox(benchmark::State& state) {
  Problem p = makeProblem();
  octane::solvers::DenseQpSettings settings;
  settings.warm_start = state.range(1) != 0;
  of::BoxAllocation box(kN, kM, settings);
  const double limit = 0.01 * static_cast<double>(state.range(0));
  const Vector ub = Vector::Constant(kN, limit);
  const Vector lb = -ub;
  // Each step perturbs e slightly (as consecutive control samples do) within the feasible set.
  std::mt19937 rng(8);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<Vector> es;
  for (int k = 0; k < 64; ++k) {
    Vector S = p.S_feasible;
    for (int i = 0; i < kN; ++i) S(i) = std::clamp(S(i) + 0.01 * N(rng), -0.475, 0.475);
    es.push_back(p.E * S);
  }
  std::size_t k = 0;
  long active = 0;
  long iterations = 0;
  for (auto _ : state) {
    box.solve(p.E, es[k++ % es.size()], p.H, lb, ub);
    active += static_cast<long>(box.activeBounds().size());
    iterations += box.iterations();
    benchmark::DoNotOptimize(box.solution().data());
  }
  state.counters["active"] =
      benchmark::Counter(static_cast<double>(active), benchmark::Counter::kAvgIterations);
  state.counters["qp_iter"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_OcaBox)->Args({1000, 1})->Args({50, 1})->Args({50, 0})->Args({48, 1})->Args({48, 0});

void BM_Stage1TwoArms(benchmark::State& state) {
  const ox::LoadReference ref;
  const of::ImpedanceLaw law;
  of::WeightedPseudoInverseIk ik(10);
  const octane::models::multibody::Transform<double> grasps[2] = {ox::paperGrasp(ox::Arm::Left),
                                                                  ox::paperGrasp(ox::Arm::Right)};
  std::mt19937 rng(9);
  std::normal_distribution<double> N(0.0, 1.0);
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::NullaryExpr(6, 10, [&] { return N(rng); });
  const of::Vector6 Jdqd = of::Vector6::Constant(0.1);
  const Vector qdot = Vector::Constant(10, 0.1);
  Vector qdd(10);
  octane::models::multibody::RigidMotion load, desired;
  of::Vector6 a;
  octane::models::multibody::Transform<double> actual;
  double t = 0.0;
  for (auto _ : state) {
    ref.evaluate(t, load);
    for (const auto& g : grasps) {
      octane::models::multibody::attachedMotion(load, g, desired);
      law.commandedAcceleration(desired, actual, Jdqd, a);
      ik.accelerations(J, Jdqd, a, qdot, qdd);
      benchmark::DoNotOptimize(qdd.data());
    }
    t += 0.01;
    if (t > 10.0) t = 0.0;
  }
}
BENCHMARK(BM_Stage1TwoArms);

}  // namespace

BENCHMARK_MAIN();
