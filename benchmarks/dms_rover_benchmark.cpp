// The exact-NMPC reference in closed loop: warm-started DMS-Ipopt samples on the rover system
// (experiments/rover RoverDmsController, docs/dms_rover.md), N = 10 intervals of 0.01 s, each
// integrated by CVODES with forward sensitivities, Gauss-Newton Hessian, Ipopt tol 1e-6.
//
// BM_RoverDmsSample/<variant>/<phase>: the samples are taken over the whole paper scenario, not
// one moment. Phase p starts from the state that the DMS-10 closed loop of paper_dms.toml recorded
// at T_p (experiments/rover/data/paper_dms_states.csv): 0: 1 s and 1: 4 s (the move), 2: 7.9 s and
// 3: 8.4 s (the end of the move, where the fast settings failed), 4: 9.5 s (the hold). From there
// one cold sample and one warm sample run untimed, then 10 warm samples are timed in closed loop
// (the plant step between samples, CVODE BDF rtol 1e-10, is excluded from the timing). Variants,
// each adding one change to the previous one (arg 0):
//   0  BDF, Newton corrector with SUNDIALS' dense LU, sensitivities in the error test, Ipopt
//      warm-start mu 1e-6, 1 thread (the settings before the speed work)
//   1  + the Newton matrix factorised and solved by Eigen's LU
//   2  + warm-start mu 1e-9
//   3  + Adams with fixed-point correctors
//   4  + sensitivities out of the error test
//   5  + the intervals integrated on 2 threads (the defaults that failed 95 of 1000 samples)
//   6  the defaults with RK4 (2 substeps per interval) instead of CVODES on 2 threads: the
//      baseline of the same run (a fixed-step integration whose optimum differs by its
//      discretisation error)
//   7  variant 3 on 2 threads: the sensitivities back in the error test, with the state's
//      tolerances (rtol 1e-8, atol 1e-10)
//   8  variant 7 with scalar sensitivity tolerances rtol 1e-6, atol 1e-8
//   9  variant 7 with scalar sensitivity tolerances rtol 1e-7, atol 1e-9 (RoverDmsSettings'
//      defaults and paper_dms.toml's DMS-10)
// Counters: the median and the largest wall time of the timed samples (ms), Ipopt iterations per
// sample, samples that did not succeed, and the time split of a sample (integration with
// sensitivities, values, Ipopt's own), means per sample.
//
// And one interval alone (BM_RoverInterval/<variant>, the CVODES settings of variants 0, 1, 3, 4
// and RK4): a single integration with the 60 sensitivity directions from the nominal state.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "octane/core/error.hpp"
#include "octane/core/ode.hpp"
#include "octane/core/rk4.hpp"
#include "octane/experiments/rover/dms.hpp"
#include "octane/experiments/rover/stage1.hpp"
#include "octane/experiments/harness/trajectory_file.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace f = octane::experiments;
namespace mb = octane::models::multibody;
namespace sv = octane::solvers;
using octane::Matrix;
using octane::Vector;

namespace {

constexpr double kDt = 0.01;
constexpr double kStart = 1.0;  // s: the move has started (BM_RoverInterval)
constexpr double kPhases[] = {1.0, 4.0, 7.9, 8.4, 9.5};  // s: recorded states, see the header
constexpr int kTimedSamples = 10;

// The recorded state at t (experiments/rover/data/paper_dms_states.csv).
Vector recordedState(double t) {
  return f::recordedStateAt(
      std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments/rover/data/paper_dms_states.csv", t,
      40);
}

const f::RoverSystem& model() {
  static const f::RoverSystem m;
  return m;
}

const f::RoverReference& reference() {
  static const f::RoverReference r(model());
  return r;
}

// The CVODES settings of a variant (0..4 as in the file's header).
// sensitivity_rtol > 0: scalar tolerances for the sensitivities (atol = rtol / 100); 0: the
// state's.
sv::CvodeSettings cvodes(int variant, double sensitivity_rtol = 0.0) {
  sv::CvodeSettings s = f::RoverDmsSettings::defaultCvodes();
  s.sensitivity_tolerances = sensitivity_rtol > 0.0 ? sv::SensitivityTolerances::Scalar
                                                    : sv::SensitivityTolerances::Estimated;
  if (sensitivity_rtol > 0.0) {
    s.sensitivity_rtol = sensitivity_rtol;
    s.sensitivity_atol = sensitivity_rtol / 100.0;
  }
  if (variant <= 2) {
    s.method = sv::CvodeMethod::Bdf;
    s.corrector = sv::CvodeCorrector::Newton;
  }
  s.sensitivity_error_control = variant <= 3;
  s.linear_solver =
      variant == 0 ? sv::CvodeLinearSolver::SundialsDense : sv::CvodeLinearSolver::EigenLu;
  return s;
}

f::RoverDmsSettings settings(int variant) {
  f::RoverDmsSettings s;
  const int integration = variant >= 7 ? 3 : std::min(variant, 4);
  s.integrator = variant == 6 ? octane::rk4Integrator({.substeps = 2})
                              : sv::cvodesIntegrator(cvodes(integration, variant == 8   ? 1e-6
                                                                         : variant == 9 ? 1e-7
                                                                                        : 0.0));
  if (variant <= 1) s.warm_start_mu = 1e-6;
  s.mpc.shooting.threads = variant >= 5 ? 2 : 1;
  return s;
}

void BM_RoverDmsSample(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  const double start = kPhases[state.range(1)];
  f::RoverDmsController dms("DMS-10", model(), settings(variant));
  octane::HeldInputOde ode(model());
  sv::CvodeSettings plant_settings;
  plant_settings.rtol = 1e-10;
  plant_settings.atol = 1e-10;
  sv::CvodeIntegrator plant(ode, plant_settings);
  Vector x = recordedState(start), u(20);
  double t = start;
  octane::ControllerStats stats;
  dms.reset(t, x);
  for (int k = 0; k < 2; ++k) {  // the cold sample and a first warm one, not timed
    dms.computeInput(t, x, reference(), u, stats);
    plant.integrate(t, t + kDt, x, u);
    t += kDt;
  }
  double iterations = 0.0, sensitivities = 0.0, values = 0.0, solver = 0.0;
  int failures = 0;
  std::vector<double> wall;
  wall.reserve(kTimedSamples);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    dms.computeInput(t, x, reference(), u, stats);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    state.PauseTiming();
    const octane::NlpResult& nlp = dms.lastResult();
    iterations += stats.iterations;
    sensitivities += nlp.evaluations.sensitivity_integration_time;
    values += nlp.evaluations.value_integration_time;
    solver += nlp.timing.solver;
    if (stats.status != octane::SolveStatus::Success) ++failures;
    plant.integrate(t, t + kDt, x, u);
    t += kDt;
    state.ResumeTiming();
  }
  const double samples = static_cast<double>(wall.size());
  std::sort(wall.begin(), wall.end());
  state.counters["median_ms"] =
      1e3 * (wall.size() % 2 == 1 ? wall[wall.size() / 2]
                                  : 0.5 * (wall[wall.size() / 2 - 1] + wall[wall.size() / 2]));
  state.counters["max_ms"] = 1e3 * wall.back();
  state.counters["ipopt_it"] = iterations / samples;
  state.counters["sens_ms"] = 1e3 * sensitivities / samples;
  state.counters["values_ms"] = 1e3 * values / samples;
  state.counters["ipopt_ms"] = 1e3 * solver / samples;
  state.counters["not_success"] = failures;
}
BENCHMARK(BM_RoverDmsSample)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 9, 1), benchmark::CreateDenseRange(0, 4, 1)})
    ->ArgNames({"variant", "phase"})
    ->Iterations(kTimedSamples)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

void BM_RoverInterval(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  octane::HeldInputOde ode(model());
  std::unique_ptr<octane::Integrator> integrator =
      variant == 6 ? octane::rk4Integrator({.substeps = 2})(ode)
                   : std::make_unique<sv::CvodeIntegrator>(ode, cvodes(variant));
  Vector x0(40), u(20);
  reference().evaluate(kStart, x0, u);
  Vector x(40);
  Matrix S_x(40, 40), S_p(40, 20);
  for (auto _ : state) {
    x = x0;
    integrator->integrateWithSensitivities(0.0, kDt, x, u, S_x, S_p);
    benchmark::DoNotOptimize(S_p.data());
  }
}
BENCHMARK(BM_RoverInterval)->Arg(0)->Arg(1)->Arg(3)->Arg(4)->Arg(6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
