// The rover system's exact quasi-LPV realisation (docs/qlpv.md) against its constrained forward
// dynamics, in one run: forwardDynamics (the baseline: one KKT solve), evaluate (A, B, d, C, D, z0
// at rho), discretise (evaluation plus the hold over dt = 0.01 s), and for scale the exact hold of
// the same affine system by the 61 x 61 augmented matrix exponential (octane::zeroOrderHold).

#include <benchmark/benchmark.h>

#include "octane/core/linear_system.hpp"
#include "octane/experiments/rover/qlpv.hpp"

namespace mb = octane::models::multibody;
namespace ox = octane::experiments;
using octane::Matrix;
using octane::Vector;

namespace {

const ox::RoverSystem& system() {
  static const ox::RoverSystem s;
  return s;
}

// A moving state near the nominal one (the same one multibody_benchmark uses).
Vector state() {
  Vector y = system().nominalState();
  for (int k = 0; k < 20; ++k) y(20 + k) = 0.05 * ((k % 5) - 2);
  return y;
}

void BM_ForwardDynamics(benchmark::State& st) {
  auto d = system().makeData();
  const Vector y = state();
  const Vector u = Vector::Zero(20);
  for (auto _ : st) {
    system().forwardDynamics(y, u, *d);
    benchmark::DoNotOptimize(d->terms.qdd);
  }
}
BENCHMARK(BM_ForwardDynamics);

void BM_QlpvEvaluate(benchmark::State& st) {
  const ox::RoverQlpv qlpv(system());
  auto d = qlpv.makeData();
  const Vector y = state();
  Matrix A(40, 40), B(40, 20), C(12, 40), D(12, 20);
  Vector dv(40), z0(12);
  for (auto _ : st) {
    qlpv.evaluate(y, *d, A, B, dv, C, D, z0);
    benchmark::DoNotOptimize(A.data());
  }
}
BENCHMARK(BM_QlpvEvaluate);

void BM_QlpvDiscretise(benchmark::State& st) {
  ox::RoverQlpvSettings set;
  set.series_order = static_cast<int>(st.range(0));
  set.max_scaled_norm = 0.01 * static_cast<double>(st.range(1));
  const ox::RoverQlpv qlpv(system(), set);
  auto d = qlpv.makeData();
  const Vector y = state();
  Matrix Ad(40, 40), Bd(40, 20), Cd(12, 40), Dd(12, 20);
  Vector dd(40), zd(12);
  for (auto _ : st) {
    qlpv.discretise(y, 0.01, *d, Ad, Bd, dd, Cd, Dd, zd);
    benchmark::DoNotOptimize(Ad.data());
  }
  st.counters["squarings"] = d->squarings;
}
// Arguments: series order, 100 x max_scaled_norm (the default is 16, 200).
BENCHMARK(BM_QlpvDiscretise)->Args({16, 200})->Args({12, 100})->Args({8, 50})->Args({4, 50});

void BM_AugmentedExponentialHold(benchmark::State& st) {
  const ox::RoverQlpv qlpv(system());
  auto d = qlpv.makeData();
  const Vector y = state();
  Matrix A(40, 40), B(40, 20), C(12, 40), D(12, 20), Bext(40, 21), Ad(40, 40), Bd(40, 21);
  Vector dv(40), z0(12);
  qlpv.evaluate(y, *d, A, B, dv, C, D, z0);
  Bext << B, dv;
  for (auto _ : st) {
    octane::zeroOrderHold(A, Bext, 0.01, Ad, Bd);
    benchmark::DoNotOptimize(Ad.data());
  }
}
BENCHMARK(BM_AugmentedExponentialHold);

}  // namespace

BENCHMARK_MAIN();
