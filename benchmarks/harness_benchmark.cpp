// Cost of the closed-loop harness itself: a 10 s run at dt = 0.01 s (1000 steps) with a trivial
// plant and controller (pure runner overhead: timing, recording, checks), against the same run
// length on the cart-pole with LQR and the CVODE plant simulator.

#include <benchmark/benchmark.h>

#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/experiments/runner.hpp"
#include "octane/experiments/simulated_plant.hpp"
#include "octane/formulations/lqr_controller.hpp"
#include "octane/models/cart_pole.hpp"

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
