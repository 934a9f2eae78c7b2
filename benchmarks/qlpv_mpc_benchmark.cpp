// One qLPV-NMPC control step on the rover system (formulations/qlpv_mpc, docs/qlpv_mpc.md) at
// N = 20, converged and real-time-iteration mode, against the 10 ms sample period, with the
// two-stage OCA-box step as the baseline of the same run. The controller runs in closed loop on
// the paper's scenario or its heavy-load variant (from t = 1 s, in the move): every benchmark
// iteration is one sample, and the plant step between samples (RK4 of the nonlinear model) is
// excluded from the timing.
//
// Counters per repetition: p50/p99/max of the step time (ms, measured around computeInput),
// mean scheduling iterations and QP iterations (factorisations) per step, the share of samples
// whose last QP was solved by the unconstrained check, and the mean model (discretisation) and
// solver (QP) time per step.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "octane/experiments/rover/qlpv_mpc.hpp"

namespace f = octane::experiments;
namespace mb = octane::models::multibody;
using octane::ControllerStats;
using octane::Vector;

namespace {

// Scenario 0: the paper's (10 kg load); 1: heavy_load.toml's 25 kg load, where the joint limits
// are active and the QPs need the interior point.
const f::RoverSystem& model(int scenario = 0) {
  static const f::RoverSystem paper;
  static const f::RoverSystem heavy = [] {
    f::RoverSystemParameters p;
    p.set("load.mass", 25.0);
    return f::RoverSystem(p);
  }();
  return scenario == 0 ? paper : heavy;
}

const f::RoverReference& reference(int scenario = 0) {
  static const f::RoverReference paper(model(0));
  static const f::RoverReference heavy(model(1));
  return scenario == 0 ? paper : heavy;
}

constexpr double kDt = 0.01;
constexpr double kStart = 1.0;  // s, the move has started
constexpr double kEnd = 8.0;    // s, wrap around before the hold

// The nonlinear plant: RK4 with 1 ms steps over one sample.
class Plant {
 public:
  explicit Plant(const f::RoverSystem& m)
      : m_(&m), d_(m.makeData()), k1_(40), k2_(40), k3_(40), k4_(40), y_(40) {}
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
    m_->calc(x, u, *d_);
    out = d_->f;
  }
  const f::RoverSystem* m_;
  std::unique_ptr<f::RoverSystemData> d_;
  Vector k1_, k2_, k3_, k4_, y_;
};

void closedLoopSteps(benchmark::State& st, octane::Controller& c, bool nmpc, int scenario = 0) {
  const f::RoverReference& ref = reference(scenario);
  const f::RoverSystem& m = model(scenario);
  Plant plant(m);
  Vector x(40), u(20), u_ref(20);
  double t = kStart;
  ref.evaluate(t, x, u_ref);
  c.reset(t, x);
  ControllerStats stats;
  // One step outside the timing: the first sample starts cold.
  c.computeInput(t, x, ref, u, stats);
  plant.step(u, x);
  t += kDt;
  std::vector<double> times;
  times.reserve(100000);
  double iterations = 0.0, qp_iterations = 0.0, model_time = 0.0, solver_time = 0.0, checked = 0.0,
         by_active_set = 0.0;
  int failures = 0;
  for (auto _ : st) {
    const auto a = std::chrono::steady_clock::now();
    c.computeInput(t, x, ref, u, stats);
    const auto b = std::chrono::steady_clock::now();
    st.PauseTiming();
    times.push_back(std::chrono::duration<double, std::milli>(b - a).count());
    iterations += stats.iterations;
    if (nmpc) {
      const auto& mpc = static_cast<const f::RoverQlpvMpcController&>(c);
      qp_iterations += mpc.qpIterations();
      checked += mpc.qpResult().unconstrained ? 1.0 : 0.0;
      by_active_set += mpc.qpResult().active_set ? 1.0 : 0.0;
    }
    model_time += stats.timing.model;
    solver_time += stats.timing.solver;
    if (stats.status != octane::SolveStatus::Success) ++failures;
    plant.step(u, x);
    t += kDt;
    if (t > kEnd) {  // back to the start of the move, cold again (outside the timing)
      t = kStart;
      ref.evaluate(t, x, u_ref);
      c.reset(t, x);
      c.computeInput(t, x, ref, u, stats);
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
  st.counters["by_check"] = checked / n;
  st.counters["by_active_set"] = by_active_set / n;
  st.counters["model_ms"] = 1e3 * model_time / n;
  st.counters["solver_ms"] = 1e3 * solver_time / n;
  st.counters["not_success"] = failures;
}

// (horizon, mode, scenario, threads): mode 0 converged, 1 rti, 2 converged with the QP's
// unconstrained and active-set checks off (every QP by the interior point), 3 converged with only
// the active-set check off; scenario 0 paper, 1 heavy load (active limits); threads for the
// stages' discretisation (QlpvMpcSettings::threads). With threads > 1 the CPU column is the
// calling thread's alone: compare wall times (p50_ms).
void BM_NmpcStep(benchmark::State& st) {
  f::RoverQlpvMpcSettings s;
  s.problem.horizon = static_cast<int>(st.range(0));
  s.mpc.mode = st.range(1) == 1 ? f::RoverSchedulingMode::RealTimeIteration
                                : f::RoverSchedulingMode::Converged;
  s.mpc.qp.try_unconstrained = st.range(1) != 2;
  s.mpc.qp.try_active_set = st.range(1) != 2 && st.range(1) != 3;
  const int scenario = static_cast<int>(st.range(2));
  s.mpc.threads = static_cast<int>(st.range(3));
  f::RoverQlpvMpcController c("nmpc", model(scenario), reference(scenario), s);
  closedLoopSteps(st, c, true, scenario);
}
// A fixed number of samples per repetition (3 s of the move) so that p99 is taken over the same
// stretch of the scenario in every case.
BENCHMARK(BM_NmpcStep)
    ->Args({20, 0, 0, 1})
    ->Args({20, 1, 0, 1})
    ->Args({20, 2, 0, 1})
    ->Args({5, 1, 0, 1})
    ->Args({20, 0, 1, 1})
    ->Args({20, 2, 1, 1})
    ->Args({20, 3, 1, 1})
    ->Args({20, 0, 0, 2})
    ->Args({20, 1, 0, 2})
    ->Args({20, 0, 1, 2})
    ->Iterations(300)
    ->Unit(benchmark::kMillisecond);

// The baseline: one two-stage OCA-box step (stage 1 + allocation) in the same closed loop.
void BM_OcaBoxStep(benchmark::State& st) {
  f::RoverAllocationSettings s;
  s.allocator = f::RoverAllocator::OcaBox;
  const int scenario = static_cast<int>(st.range(0));
  f::RoverAllocationController c("oca_box", model(scenario), reference(scenario).load(), s);
  closedLoopSteps(st, c, false, scenario);
}
BENCHMARK(BM_OcaBoxStep)->Arg(0)->Arg(1)->Iterations(300)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
