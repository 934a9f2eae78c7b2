// Automatic derivatives (octane/core/autodiff.hpp) against hand-written ones, in one run: the
// cart-pole written once on a templated scalar (models/validation autodiff_cart_pole.hpp) vs the
// hand-written CartPole (models/simple), for calc, calcDiff and a whole DMS-Ipopt solve; and a
// cost with an exact forward-over-forward Hessian vs the hand-written quadratic terms.
// Results and the command: benchmarks/RESULTS.md.
#include <benchmark/benchmark.h>

#include <memory>

#include "octane/core/autodiff.hpp"
#include "octane/core/cost.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/models/validation/autodiff_cart_pole.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"

namespace {

using octane::Matrix;
using octane::Vector;

const Vector& samplePoint() {
  static const Vector x = (Vector(4) << 0.3, 0.7, -0.4, 1.1).finished();
  return x;
}

template <class Model>
void calcDiff(benchmark::State& state, const Model& model) {
  auto ws = model.makeWorkspace();
  const Vector u = Vector::Constant(1, 2.0);
  for (auto _ : state) {
    model.calcDiff(samplePoint(), u, *ws);
    benchmark::DoNotOptimize(ws->fx.data());
  }
}

template <class Model>
void calc(benchmark::State& state, const Model& model) {
  auto ws = model.makeWorkspace();
  const Vector u = Vector::Constant(1, 2.0);
  for (auto _ : state) {
    model.calc(samplePoint(), u, *ws);
    benchmark::DoNotOptimize(ws->f.data());
  }
}

void BM_CartPoleCalcHand(benchmark::State& state) { calc(state, octane::models::CartPole()); }
void BM_CartPoleCalcAutoDiff(benchmark::State& state) {
  calc(state, *octane::models::makeAutoDiffCartPole());
}
void BM_CartPoleCalcDiffHand(benchmark::State& state) {
  calcDiff(state, octane::models::CartPole());
}
void BM_CartPoleCalcDiffAutoDiff(benchmark::State& state) {
  calcDiff(state, *octane::models::makeAutoDiffCartPole());
}

// 1/2 x^T Q x + 1/2 r u^2 with diagonal Q: hand-written (two quadratic terms in a sum) vs the same
// function in autodiff with its exact Hessian.
void BM_CostCalcDiffHand(benchmark::State& state) {
  octane::CostSum sum("hand", 4, 1);
  sum.add(std::make_unique<octane::QuadraticStateCost>(
      "x", Eigen::Vector4d(1.0, 5.0, 0.1, 0.1).asDiagonal().toDenseMatrix(), 1));
  sum.add(std::make_unique<octane::QuadraticInputCost>("u", 4, 0.01 * Matrix::Identity(1, 1)));
  auto d = sum.makeWorkspace();
  const Vector u = Vector::Constant(1, 2.0), zx = Vector::Zero(4), zu = Vector::Zero(1);
  for (auto _ : state) {
    sum.calcDiff(samplePoint(), u, zx, zu, *d);
    benchmark::DoNotOptimize(d->lxx.data());
  }
}

void BM_CostCalcDiffAutoDiff(benchmark::State& state) {
  auto cost = octane::makeAutoDiffCost<4, 1>("autodiff", [](const auto& x, const auto& u) {
    return 0.5 * (x[0] * x[0] + 5.0 * x[1] * x[1] + 0.1 * x[2] * x[2] + 0.1 * x[3] * x[3]) +
           0.005 * u[0] * u[0];
  });
  auto d = cost->makeWorkspace();
  const Vector u = Vector::Constant(1, 2.0), zx = Vector::Zero(4), zu = Vector::Zero(1);
  for (auto _ : state) {
    cost->calcDiff(samplePoint(), u, zx, zu, *d);
    benchmark::DoNotOptimize(d->lxx.data());
  }
}

// A whole DMS-Ipopt solve (N = 20, RK4, finite-difference Hessian of the sensitivities): the
// stabilisation of the tilted pole, cold start.
void dmsSolve(benchmark::State& state, const octane::ContinuousDynamics& model) {
  octane::OptimalControlProblem ocp(model, 20, 0.05);
  ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "x", Eigen::Vector4d(1.0, 5.0, 0.1, 0.1).asDiagonal().toDenseMatrix(), 1));
  ocp.addStageCost(
      std::make_unique<octane::QuadraticInputCost>("u", 4, 0.01 * Matrix::Identity(1, 1)));
  ocp.addInputBound("cart force", -10.0, 10.0);
  octane::formulations::MultipleShootingNlp nlp(ocp);
  octane::solvers::IpoptSolver ipopt;
  octane::NlpResult r;
  const Vector x0 = (Vector(4) << 0.1, 0.3, 0.0, 0.0).finished();
  for (auto _ : state) {
    nlp.setInitialState(x0);
    nlp.setInitialTrajectory(x0.replicate(1, 21), Matrix::Zero(1, 20));
    ipopt.solve(nlp, r);
    benchmark::DoNotOptimize(r.objective);
  }
  state.counters["iterations"] = r.iterations;
}

void BM_DmsSolveHand(benchmark::State& state) { dmsSolve(state, octane::models::CartPole()); }
void BM_DmsSolveAutoDiff(benchmark::State& state) {
  const auto model = octane::models::makeAutoDiffCartPole();
  dmsSolve(state, *model);
}

BENCHMARK(BM_CartPoleCalcHand);
BENCHMARK(BM_CartPoleCalcAutoDiff);
BENCHMARK(BM_CartPoleCalcDiffHand);
BENCHMARK(BM_CartPoleCalcDiffAutoDiff);
BENCHMARK(BM_CostCalcDiffHand);
BENCHMARK(BM_CostCalcDiffAutoDiff);
BENCHMARK(BM_DmsSolveHand)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DmsSolveAutoDiff)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
