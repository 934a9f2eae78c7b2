// A complete experiment driver in a few lines: a double integrator stabilised by LQR from an
// offset, simulated with the exact discrete model of the controller's sample time.
#include <cmath>
#include <cstdio>
#include <memory>

#include <octane/core/linear_system.hpp>
#include <octane/core/problem.hpp>
#include <octane/formulations/lqr/lqr_controller.hpp>
#include <octane/models/simple/double_integrator.hpp>

int main() {
  octane::models::DoubleIntegrator model(2.0);
  const double dt = 0.05;
  octane::OptimalControlProblem problem(model, 20, dt);
  problem.addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "tracking", octane::Matrix::Identity(2, 2), model.nu()));
  problem.addStageCost(std::make_unique<octane::QuadraticInputCost>(
      "effort", model.nx(), 0.1 * octane::Matrix::Identity(1, 1)));

  // Linearised at the upright equilibrium (x, u) = (0, 0).
  octane::formulations::LqrController lqr(problem, octane::Vector::Zero(2),
                                          octane::Vector::Zero(1));
  octane::ConstantReference origin(octane::Vector::Zero(2), octane::Vector::Zero(1));

  octane::Vector x(2);
  x << 1.0, 0.0;
  octane::Vector u(1);
  octane::ControllerStats stats;
  lqr.reset(0.0, x);
  for (int k = 0; k < 200; ++k) {
    lqr.computeInput(k * dt, x, origin, u, stats);
    x = lqr.Ad() * x + lqr.Bd() * u;
  }
  std::printf("final state after 10 s: position %.3e, velocity %.3e\n", x[0], x[1]);
  return x.norm() < 1e-3 ? 0 : 1;
}
