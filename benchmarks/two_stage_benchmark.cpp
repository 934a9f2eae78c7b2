// One control step of the paper's two-stage controllers on the rover system (formulations/
// two_stage): stage 1 plus the allocation, model terms included, against the model terms alone
// (RoverSystem::computeTerms: both trees' G, c, J, Jdot qdot and the load terms) and the
// constrained forward dynamics, all in the same run. OCA-box is measured twice: at the paper's
// limits (no bound active, so OCA's solution is the answer) and with joints 3 and 4 limited so
// that bounds are active at every step (the QP runs).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/stage1.hpp"

namespace {

using octane::Vector;
namespace of = octane::experiments;
using of::RoverSystem;

const RoverSystem& model() {
  static const RoverSystem m;
  return m;
}

const of::RoverReference& reference() {
  static const of::RoverReference r(model());
  return r;
}

// States along the reference, slightly perturbed (a closed loop visits states like these).
const std::vector<Vector>& states() {
  static const std::vector<Vector> ys = [] {
    std::mt19937 rng(1);
    std::normal_distribution<double> N(0.0, 1.0);
    std::vector<Vector> out;
    Vector y(40), u(20);
    for (int k = 0; k < 64; ++k) {
      reference().evaluate(0.15 * k, y, u);
      for (int i = 0; i < 20; ++i) y(i) += 1e-3 * N(rng);
      for (int i = 20; i < 40; ++i) y(i) += 1e-2 * N(rng);
      out.push_back(y);
    }
    return out;
  }();
  return ys;
}

void BM_ModelTerms(benchmark::State& state) {
  auto d = model().makeData();
  std::size_t k = 0;
  for (auto _ : state) {
    model().computeTerms(states()[k++ % states().size()], *d);
    benchmark::DoNotOptimize(d->terms.arm[0].G.data());
  }
}
BENCHMARK(BM_ModelTerms);

void BM_ForwardDynamics(benchmark::State& state) {
  auto d = model().makeData();
  const Vector u = Vector::Zero(20);
  std::size_t k = 0;
  for (auto _ : state) {
    model().forwardDynamics(states()[k++ % states().size()], u, *d);
    benchmark::DoNotOptimize(d->terms.qdd.data());
  }
}
BENCHMARK(BM_ForwardDynamics);

void BM_Stage1(benchmark::State& state) {
  auto d = model().makeData();
  of::RoverStage1 stage1(model(), reference().load());
  of::RoverStage1Output out;
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % states().size();
    state.PauseTiming();
    model().computeTerms(states()[i], *d);
    state.ResumeTiming();
    stage1.compute(0.15 * static_cast<double>(i), states()[i], *d, out);
    benchmark::DoNotOptimize(out.qdd.data());
  }
}
BENCHMARK(BM_Stage1);

void step(benchmark::State& state, of::RoverAllocationSettings s) {
  of::RoverAllocationController c("bench", model(), reference().load(), s);
  Vector u(20);
  octane::ControllerStats stats;
  c.reset(0.0, states()[0]);
  std::size_t k = 0;
  double qp_steps = 0, fallbacks = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % states().size();
    c.computeInput(0.15 * static_cast<double>(i), states()[i], reference(), u, stats);
    benchmark::DoNotOptimize(u.data());
    qp_steps += stats.iterations > 0 ? 1 : 0;
    fallbacks += stats.status == octane::SolveStatus::Fallback ? 1 : 0;
  }
  // Share of steps where OCA-box's QP ran (bounds active) and where it fell back.
  state.counters["qp_share"] = qp_steps / static_cast<double>(k);
  state.counters["fallback_share"] = fallbacks / static_cast<double>(k);
}

void BM_LsStep(benchmark::State& state) {
  of::RoverAllocationSettings s;
  s.allocator = of::RoverAllocator::LeastSquares;
  step(state, s);
}
BENCHMARK(BM_LsStep);

void BM_OcaStep(benchmark::State& state) { step(state, {}); }
BENCHMARK(BM_OcaStep);

void BM_OcaBoxStep(benchmark::State& state) {
  of::RoverAllocationSettings s;
  s.allocator = of::RoverAllocator::OcaBox;
  step(state, s);
}
BENCHMARK(BM_OcaBoxStep);

void BM_OcaBoxStepActiveBounds(benchmark::State& state) {
  of::RoverAllocationSettings s;
  s.allocator = of::RoverAllocator::OcaBox;
  s.joint_torque_limit = {300, 300, 130, 12, 100, 100, 100};
  step(state, s);
}
BENCHMARK(BM_OcaBoxStepActiveBounds);

}  // namespace

BENCHMARK_MAIN();
