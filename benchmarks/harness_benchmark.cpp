// Cost of the closed-loop harness itself: a 10 s run at dt = 0.01 s (1000 steps) with a trivial
// plant and controller (pure runner overhead: timing, recording, checks), against the same run
// length on the cart-pole with LQR and the CVODE plant simulator, and the overhead of plant faults.

#include <benchmark/benchmark.h>

#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/experiments/harness/plant_faults.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/experiments/harness/simulated_plant.hpp"
#include "octane/formulations/lqr/lqr_controller.hpp"
#include "octane/models/simple/cart_pole.hpp"

namespace {

using namespace octane;
using namespace octane::experiments;

class ExactDoubleIntegrator final : public Plant {
 public:
  ExactDoubleIntegrator() : Plant("double integrator", 2, 1) {}

 protected:
  void doReset(double, const VectorCRef&) override {}
  void doStep(double, double dt, VectorRef x, const VectorCRef& u) override {
    x[0] += dt * x[1] + 0.5 * dt * dt * u[0];
    x[1] += dt * u[0];
  }
};

class PdController final : public Controller {
 public:
  PdController() : Controller("pd", 2, 1) {}

 protected:
  void doReset(double, const VectorCRef&) override {}
  void doComputeInput(double, const VectorCRef& x, const ReferenceTrajectory&, VectorRef u,
                      ControllerStats&) override {
    u[0] = -2.0 * x[0] - 3.0 * x[1];
  }
};

void BM_RunnerOverhead(benchmark::State& state) {
  ExactDoubleIntegrator plant;
  PdController controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, {10.0, 0.01, Vector::Ones(2)});
  for (auto _ : state) benchmark::DoNotOptimize(runner.run().x(0, 1000));
}
BENCHMARK(BM_RunnerOverhead)->Unit(benchmark::kMicrosecond);

// The same run through FaultyPlant with every fault on (a stuck and a limited actuator, Gaussian
// noise and bias on both states, a latency that splits each sample in two plant steps): the cost
// of the fault layer, against BM_RunnerOverhead as the baseline.
void BM_RunnerWithFaults(benchmark::State& state) {
  ExactDoubleIntegrator inner;
  PlantFaults faults;
  ActuatorFault stuck;
  stuck.kind = ActuatorFault::Kind::Stuck;
  stuck.time = 5.0;
  faults.actuators.push_back(stuck);
  ActuatorFault limit;
  limit.kind = ActuatorFault::Kind::Limit;
  limit.time = 2.0;
  limit.scale = 0.5;
  faults.actuators.push_back(limit);
  faults.noise_std = Vector::Constant(2, 1e-3);
  faults.bias = Vector::Constant(2, 1e-3);
  faults.seed = 1;
  faults.latency = 0.004;
  FaultyPlant plant(inner, faults, Vector::Constant(1, -3.0), Vector::Constant(1, 3.0));
  PdController controller;
  ConstantReference reference(Vector::Zero(2), Vector::Zero(1));
  ClosedLoopRunner runner(plant, controller, reference, {10.0, 0.01, Vector::Ones(2)});
  for (auto _ : state) benchmark::DoNotOptimize(runner.run().x(0, 1000));
}
BENCHMARK(BM_RunnerWithFaults)->Unit(benchmark::kMicrosecond);

void BM_CartPoleLqrCvode(benchmark::State& state) {
  models::CartPole model;
  OptimalControlProblem problem(model, 100, 0.01);
  problem.addStageCost(std::make_unique<QuadraticStateCost>(
      "state", Vector::Constant(4, 1.0).asDiagonal().toDenseMatrix(), 1));
  problem.addStageCost(std::make_unique<QuadraticInputCost>("input", 4, Matrix::Identity(1, 1)));
  formulations::LqrController controller(problem, Vector::Zero(4), Vector::Zero(1));
  SimulatedPlant plant(model);
  ConstantReference reference(Vector::Zero(4), Vector::Zero(1));
  Vector x0(4);
  x0 << 0.5, 0.2, 0.0, 0.0;
  ClosedLoopRunner runner(plant, controller, reference, {10.0, 0.01, x0});
  for (auto _ : state) benchmark::DoNotOptimize(runner.run().x(0, 1000));
}
BENCHMARK(BM_CartPoleLqrCvode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
