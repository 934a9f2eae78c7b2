// The exact-NMPC reference in closed loop: one warm-started DMS-Ipopt sample on the rover system
// (experiments/rover RoverDmsController, docs/dms_rover.md), N = 10 intervals of 0.01 s, each
// integrated by CVODES with forward sensitivities, Gauss-Newton Hessian, Ipopt tol 1e-6. Every
// benchmark iteration is one sample of the paper scenario's move (from t = 1 s, after one cold,
// untimed sample); the plant step between samples (CVODE BDF, rtol 1e-10) is excluded from the
// timing. Variants, each adding one change to the previous one (arg 0):
//   0  BDF, Newton corrector with SUNDIALS' dense LU, sensitivities in the error test, Ipopt
//      warm-start mu 1e-6, 1 thread (the settings before the changes)
//   1  + the Newton matrix factorised and solved by Eigen's LU
//   2  + warm-start mu 1e-9
//   3  + Adams with fixed-point correctors
//   4  + sensitivities out of the error test (RoverDmsSettings' defaults)
//   5  + the intervals integrated on 2 threads
//   6  the defaults with RK4 (2 substeps per interval) instead of CVODES: the baseline of the
//      same run (a fixed-step integration whose optimum differs by its discretisation error)
// Counters: Ipopt iterations per sample, and the time split of a sample (integration with
// sensitivities, values, Ipopt's own), all means per sample.
//
// And one interval alone (BM_RoverInterval/<variant>, the CVODES settings of variants 0, 1, 3, 4
// and RK4): a single integration with the 60 sensitivity directions from the nominal state.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>

#include "octane/core/ode.hpp"
#include "octane/core/rk4.hpp"
#include "octane/experiments/rover_dms.hpp"
#include "octane/experiments/rover_stage1.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace f = octane::experiments;
namespace mb = octane::models::multibody;
namespace sv = octane::solvers;
using octane::Matrix;
using octane::Vector;

namespace {

constexpr double kDt = 0.01;
constexpr double kStart = 1.0;  // s: the move has started

const mb::RoverSystem& model() {
  static const mb::RoverSystem m;
  return m;
}

const f::RoverReference& reference() {
  static const f::RoverReference r(model());
  return r;
}

// The CVODES settings of a variant (0..4 as in the file's header).
sv::CvodeSettings cvodes(int variant) {
  sv::CvodeSettings s = f::RoverDmsSettings::defaultCvodes();
  if (variant <= 2) {
    s.method = sv::CvodeMethod::Bdf;
    s.corrector = sv::CvodeCorrector::Newton;
  }
  if (variant <= 3) s.sensitivity_error_control = true;
  s.linear_solver =
      variant == 0 ? sv::CvodeLinearSolver::SundialsDense : sv::CvodeLinearSolver::EigenLu;
  return s;
}

f::RoverDmsSettings settings(int variant) {
  f::RoverDmsSettings s;
  s.integrator = variant == 6 ? octane::rk4Integrator({.substeps = 2})
                              : sv::cvodesIntegrator(cvodes(std::min(variant, 4)));
  if (variant <= 1) s.warm_start_mu = 1e-6;
  s.mpc.shooting.threads = variant == 5 ? 2 : 1;
  return s;
}

void BM_RoverDmsSample(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  f::RoverDmsController dms("DMS-10", model(), settings(variant));
  octane::HeldInputOde ode(model());
  sv::CvodeSettings plant_settings;
  plant_settings.rtol = 1e-10;
  plant_settings.atol = 1e-10;
  sv::CvodeIntegrator plant(ode, plant_settings);
  Vector x(40), u_ref(20), u(20);
  reference().evaluate(kStart, x, u_ref);
  double t = kStart;
  octane::ControllerStats stats;
  dms.reset(t, x);
  dms.computeInput(t, x, reference(), u, stats);  // the cold sample, not timed
  plant.integrate(t, t + kDt, x, u);
  t += kDt;
  double iterations = 0.0, sensitivities = 0.0, values = 0.0, solver = 0.0;
  int samples = 0, failures = 0;
  for (auto _ : state) {
    dms.computeInput(t, x, reference(), u, stats);
    state.PauseTiming();
    const octane::NlpResult& nlp = dms.lastResult();
    iterations += stats.iterations;
    sensitivities += nlp.evaluations.sensitivity_integration_time;
    values += nlp.evaluations.value_integration_time;
    solver += nlp.timing.solver;
    if (stats.status != octane::SolveStatus::Success) ++failures;
    ++samples;
    plant.integrate(t, t + kDt, x, u);
    t += kDt;
    state.ResumeTiming();
  }
  state.counters["ipopt_it"] = iterations / samples;
  state.counters["sens_ms"] = 1e3 * sensitivities / samples;
  state.counters["values_ms"] = 1e3 * values / samples;
  state.counters["ipopt_ms"] = 1e3 * solver / samples;
  state.counters["not_success"] = failures;
}
BENCHMARK(BM_RoverDmsSample)
    ->DenseRange(0, 6)
    ->Iterations(8)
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
