// One qLPV-NMPC control step on the rover system (formulations/qlpv_mpc, docs/qlpv_mpc.md) at
// N = 20, converged and real-time-iteration mode, against the 10 ms sample period, with the
// two-stage OCA-box step as the baseline of the same run. The controller runs in closed loop on
// the paper's scenario (from t = 1 s, in the move): every benchmark iteration is one sample, and
// the plant step between samples (RK4 of the nonlinear model) is excluded from the timing.
//
// Counters per repetition: p50/p99/max of the step time (ms, measured around computeInput),
// mean scheduling iterations and QP (IPM) iterations per step, and the mean model
// (discretisation) and solver (QP) time per step.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "octane/formulations/qlpv_mpc/rover_qlpv_mpc.hpp"

namespace f = octane::formulations;
namespace mb = octane::models::multibody;
using octane::ControllerStats;
using octane::Vector;

namespace {

const mb::RoverSystem& model() {
  static const mb::RoverSystem m;
  return m;
}

const f::RoverReference& reference() {
  static const f::RoverReference r(model());
  return r;
}

constexpr double kDt = 0.01;
constexpr double kStart = 1.0;  // s, the move has started
constexpr double kEnd = 8.0;    // s, wrap around before the hold

// The nonlinear plant: RK4 with 1 ms steps over one sample.
class Plant {
 public:
  Plant() : d_(model().makeData()), k1_(40), k2_(40), k3_(40), k4_(40), y_(40) {}
  void step(const Vector& u, Vector& x) {
    constexpr int kSubsteps = 10;
    const double h = kDt / kSubsteps;
    for (int s = 0; s < kSubsteps; ++s) {
      f(x, u, k1_);
      y_ = x + 0.5 * h * k1_;
      f(y_, u, k2_);
      y_ = x + 0.5 * h * k2_;
      f(y_, u, k3_);
      y_ = x + h * k3_;
      f(y_, u, k4_);
      x += h / 6.0 * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    }
  }

 private:
  void f(const Vector& x, const Vector& u, Vector& out) {
    model().calc(x, u, *d_);
    out = d_->f;
  }
  std::unique_ptr<mb::RoverSystemData> d_;
  Vector k1_, k2_, k3_, k4_, y_;
};

void closedLoopSteps(benchmark::State& st, octane::Controller& c, bool nmpc) {
  Plant plant;
  Vector x(40), u(20), u_ref(20);
  double t = kStart;
  reference().evaluate(t, x, u_ref);
  c.reset(t, x);
  ControllerStats stats;
  // One step outside the timing: the first sample starts cold.
  c.computeInput(t, x, reference(), u, stats);
  plant.step(u, x);
  t += kDt;
  std::vector<double> times;
  times.reserve(100000);
  double iterations = 0.0, qp_iterations = 0.0, model_time = 0.0, solver_time = 0.0;
  int failures = 0;
  for (auto _ : st) {
    const auto a = std::chrono::steady_clock::now();
    c.computeInput(t, x, reference(), u, stats);
    const auto b = std::chrono::steady_clock::now();
    st.PauseTiming();
    times.push_back(std::chrono::duration<double, std::milli>(b - a).count());
    iterations += stats.iterations;
    if (nmpc) qp_iterations += static_cast<const f::RoverQlpvMpcController&>(c).qpIterations();
    model_time += stats.timing.model;
    solver_time += stats.timing.solver;
    if (stats.status != octane::SolveStatus::Success) ++failures;
    plant.step(u, x);
    t += kDt;
    if (t > kEnd) {  // back to the start of the move, cold again (outside the timing)
      t = kStart;
      reference().evaluate(t, x, u_ref);
      c.reset(t, x);
      c.computeInput(t, x, reference(), u, stats);
      plant.step(u, x);
      t += kDt;
    }
    st.ResumeTiming();
  }
  std::sort(times.begin(), times.end());
  const auto n = static_cast<double>(times.size());
  auto at = [&](double q) {
    return times[std::min(times.size() - 1, static_cast<std::size_t>(q * (n - 1) + 0.5))];
  };
  st.counters["p50_ms"] = at(0.5);
  st.counters["p99_ms"] = at(0.99);
  st.counters["max_ms"] = times.back();
  st.counters["sched_iterations"] = iterations / n;
  st.counters["qp_iterations"] = qp_iterations / n;
  st.counters["model_ms"] = 1e3 * model_time / n;
  st.counters["solver_ms"] = 1e3 * solver_time / n;
  st.counters["not_success"] = failures;
}

void BM_NmpcStep(benchmark::State& st) {
  f::RoverQlpvMpcSettings s;
  s.horizon = static_cast<int>(st.range(0));
  s.mode = st.range(1) == 0 ? f::RoverSchedulingMode::Converged
                            : f::RoverSchedulingMode::RealTimeIteration;
  f::RoverQlpvMpcController c("nmpc", model(), reference(), s);
  closedLoopSteps(st, c, true);
}
// (horizon, mode: 0 converged, 1 rti)
// A fixed number of samples per repetition (3 s of the move) so that p99 is taken over the same
// stretch of the scenario in every case.
BENCHMARK(BM_NmpcStep)
    ->Args({20, 0})
    ->Args({20, 1})
    ->Args({5, 1})
    ->Iterations(300)
    ->Unit(benchmark::kMillisecond);

// The baseline: one two-stage OCA-box step (stage 1 + allocation) in the same closed loop.
void BM_OcaBoxStep(benchmark::State& st) {
  f::RoverAllocationSettings s;
  s.allocator = f::RoverAllocator::OcaBox;
  f::RoverAllocationController c("oca_box", model(), reference().load(), s);
  closedLoopSteps(st, c, false);
}
BENCHMARK(BM_OcaBoxStep)->Iterations(300)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
