// NLP solves by multiple shooting + Ipopt: time split of a solve (integration and sensitivities,
// other function evaluations, Ipopt's own work), and warm-started MPC samples against cold ones
// on the same sequence of measured states, in one run; each with the intervals integrated by RK4
// (2 substeps, the baseline) and by CVODES with forward sensitivities (the exact-NMPC reference).
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "octane/core/rk4.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace {

using octane::Matrix;
using octane::Vector;

std::unique_ptr<octane::OptimalControlProblem> cartPoleMpcProblem(
    const octane::models::CartPole& model, int N) {
  auto ocp = std::make_unique<octane::OptimalControlProblem>(model, N, 2.0 / N);
  ocp->addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Eigen::Vector4d(1.0, 5.0, 0.1, 0.1).asDiagonal().toDenseMatrix(), 1));
  ocp->addStageCost(
      std::make_unique<octane::QuadraticInputCost>("force", 4, Matrix::Identity(1, 1)), 0.01);
  ocp->addStageConstraint(std::make_unique<octane::InputBounds>(
      "force limit", 4, Vector::Constant(1, -15.0), Vector::Constant(1, 15.0)));
  ocp->addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("terminal", 100.0 * Matrix::Identity(4, 4), 1));
  return ocp;
}

/// Measured states of a closed-loop swing-up (MPC on the model itself, sampled every dt).
std::vector<Vector> swingUpStates(int N, int samples) {
  octane::models::CartPole model;
  auto ocp = cartPoleMpcProblem(model, N);
  auto ipopt = octane::solvers::makeIpoptMpcSolvers();
  octane::formulations::MultipleShootingController mpc("mpc", *ocp, std::move(ipopt.cold), {},
                                                       octane::rk4Integrator({.substeps = 2}),
                                                       std::move(ipopt.warm));
  octane::ConstantReference ref(Vector::Zero(4), Vector::Zero(1));
  Vector x(4);
  x << 0.0, std::numbers::pi, 0.0, 0.0;
  mpc.reset(0.0, x);
  std::vector<Vector> states;
  Vector u(1);
  octane::ControllerStats stats;
  for (int k = 0; k < samples; ++k) {
    states.push_back(x);
    mpc.computeInput(k * ocp->dt(), x, ref, u, stats);
    x = mpc.nlp().states(mpc.lastResult().x).col(1);  // the model's own prediction
  }
  return states;
}

enum class Integrator { Rk4, Cvodes };

octane::IntegratorFactory shootingIntegrator(Integrator integrator) {
  if (integrator == Integrator::Cvodes) {
    octane::solvers::CvodeSettings cvodes;
    cvodes.method = octane::solvers::CvodeMethod::Adams;
    cvodes.rtol = 1e-8;
    cvodes.atol = 1e-10;
    return octane::solvers::cvodesIntegrator(cvodes);
  }
  return octane::rk4Integrator({.substeps = 2});
}

void runMpc(benchmark::State& state, bool warm, Integrator integrator = Integrator::Rk4) {
  const int N = static_cast<int>(state.range(0));
  const int samples = 40;
  static std::vector<Vector> states;
  static int states_for = -1;
  if (states_for != N) {
    states = swingUpStates(N, samples);
    states_for = N;
  }
  octane::models::CartPole model;
  auto ocp = cartPoleMpcProblem(model, N);
  octane::formulations::MultipleShootingMpcSettings s;
  s.warm_start = warm;
  auto ipopt = octane::solvers::makeIpoptMpcSolvers();
  octane::formulations::MultipleShootingController mpc(
      "mpc", *ocp, std::move(ipopt.cold), s, shootingIntegrator(integrator), std::move(ipopt.warm));
  octane::ConstantReference ref(Vector::Zero(4), Vector::Zero(1));
  Vector u(1);
  octane::ControllerStats stats;
  double iterations = 0, integration = 0, model_time = 0, solver = 0, solves = 0;
  int k = 0;
  for (auto _ : state) {
    if (k == 0) {
      // The first sample of a sequence is always cold: keep it out of the measurement.
      state.PauseTiming();
      mpc.reset(0.0, states[0]);
      mpc.computeInput(0.0, states[0], ref, u, stats);
      k = 1;
      state.ResumeTiming();
    }
    mpc.computeInput(k * ocp->dt(), states[static_cast<std::size_t>(k)], ref, u, stats);
    benchmark::DoNotOptimize(u.data());
    if (stats.status != octane::SolveStatus::Success) state.SkipWithError("MPC solve failed");
    iterations += stats.iterations;
    integration += stats.timing.integrator;
    model_time += stats.timing.model + stats.timing.derivatives;
    solver += stats.timing.solver;
    solves += 1;
    k = (k + 1) % samples;
  }
  state.counters["ipopt_iterations"] = iterations / solves;
  state.counters["integration_ms"] = 1e3 * integration / solves;
  state.counters["other_evaluations_ms"] = 1e3 * model_time / solves;
  state.counters["ipopt_own_ms"] = 1e3 * solver / solves;
}

void BM_MpcCold(benchmark::State& state) { runMpc(state, false); }
void BM_MpcWarm(benchmark::State& state) { runMpc(state, true); }
void BM_MpcColdCvodes(benchmark::State& state) { runMpc(state, false, Integrator::Cvodes); }
void BM_MpcWarmCvodes(benchmark::State& state) { runMpc(state, true, Integrator::Cvodes); }
BENCHMARK(BM_MpcCold)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MpcWarm)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MpcColdCvodes)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MpcWarmCvodes)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
