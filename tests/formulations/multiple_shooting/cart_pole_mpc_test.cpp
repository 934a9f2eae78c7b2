// Cart-pole swing-up: solved open loop by multiple shooting, then run as MPC in the closed-loop
// harness against a finely integrated plant.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>

#include "octane/core/rk4.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"

namespace {

using octane::Matrix;
using octane::SolveStatus;
using octane::Vector;
using octane::VectorCRef;
using octane::VectorRef;

/// The model with a held input, integrated by RK4 with many substeps: the "true" plant.
class Rk4Plant final : public octane::experiments::Plant {
 public:
  explicit Rk4Plant(const octane::ContinuousDynamics& model)
      : Plant("rk4 plant", model.nx(), model.nu(), model.stateNames(), model.inputNames()),
        ode_(model),
        rk4_(ode_, {.substeps = 20}) {}

 protected:
  void doReset(double, const VectorCRef&) override {}
  void doStep(double t, double dt, VectorRef x, const VectorCRef& u) override {
    rk4_.integrate(t, t + dt, x, u);
  }

 private:
  octane::HeldInputOde ode_;
  octane::Rk4Integrator rk4_;
};

void addSwingUpTerms(octane::OptimalControlProblem& ocp) {
  ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Eigen::Vector4d(1.0, 5.0, 0.1, 0.1).asDiagonal().toDenseMatrix(), 1));
  ocp.addStageCost(std::make_unique<octane::QuadraticInputCost>("force", 4, Matrix::Identity(1, 1)),
                   0.01);
  ocp.addStageConstraint(std::make_unique<octane::InputBounds>(
      "force limit", 4, Vector::Constant(1, -15.0), Vector::Constant(1, 15.0)));
}

const Eigen::Vector4d kHanging(0.0, std::numbers::pi, 0.0, 0.0);

TEST(CartPoleSwingUp, OpenLoopReachesUprightWithinTheForceLimit) {
  octane::models::CartPole model;
  octane::OptimalControlProblem ocp(model, 50, 0.05);
  addSwingUpTerms(ocp);
  ocp.addTerminalConstraint(
      std::make_unique<octane::StateBounds>("upright", Vector::Zero(4), Vector::Zero(4), 1));
  octane::formulations::MultipleShootingNlp nlp(ocp, {}, octane::rk4Integrator({.substeps = 2}));
  nlp.setInitialState(kHanging);
  nlp.setInitialGuessBySimulation(Matrix::Zero(1, 50));
  octane::solvers::IpoptSolver ipopt;
  const auto r = ipopt.solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::Success) << r.solver_status;
  EXPECT_LT(r.constraint_violation, 1e-6) << r.worst_violation;
  const Matrix U = nlp.inputs(r.x);
  EXPECT_LE(U.cwiseAbs().maxCoeff(), 15.0 + 1e-6);
  EXPECT_GT(U.cwiseAbs().maxCoeff(), 5.0);  // a swing-up needs real force
  // Replaying the inputs on the finely integrated plant ends near upright.
  Rk4Plant plant(model);
  Vector x = kHanging;
  plant.reset(0.0, x);
  for (int k = 0; k < 50; ++k) plant.step(0.05 * k, 0.05, x, U.col(k));
  EXPECT_LT(x.norm(), 0.05) << x.transpose();
  std::cout << "[cart-pole open loop] " << r.iterations << " iterations, " << r.timing.total
            << " s, plant end state " << x.transpose() << "\n";
}

TEST(CartPoleSwingUp, MpcSwingsUpAndWarmStartsAreCheaper) {
  octane::models::CartPole model;
  octane::OptimalControlProblem ocp(model, 40, 0.05);
  addSwingUpTerms(ocp);
  ocp.addTerminalCost(
      std::make_unique<octane::QuadraticStateCost>("terminal", 100.0 * Matrix::Identity(4, 4), 1));
  auto ipopt = octane::solvers::makeIpoptMpcSolvers();  // tol 1e-6, 200 iterations, warm mu 1e-6
  octane::formulations::MultipleShootingController mpc("mpc", ocp, std::move(ipopt.cold), {},
                                                       octane::rk4Integrator({.substeps = 2}),
                                                       std::move(ipopt.warm));
  Rk4Plant plant(model);
  octane::ConstantReference reference(Vector::Zero(4), Vector::Zero(1));
  octane::experiments::RunSettings run;
  run.duration = 4.0;
  run.dt = 0.05;
  run.x0 = kHanging;
  const auto record = octane::experiments::runClosedLoop(plant, mpc, reference, run);
  const Vector x_end = record.x.col(record.x.cols() - 1);
  EXPECT_LT(std::abs(x_end[1]), 0.05) << x_end.transpose();
  EXPECT_LE(record.u.cwiseAbs().maxCoeff(), 15.0 + 1e-6);
  int failures = 0;
  double warm_iterations = 0.0;
  for (std::size_t k = 0; k < record.stats.size(); ++k) {
    if (record.stats[k].status != SolveStatus::Success) ++failures;
    if (k > 0) warm_iterations += record.stats[k].iterations;
  }
  warm_iterations /= static_cast<double>(record.stats.size() - 1);
  EXPECT_EQ(failures, 0);
  // The first sample is cold; the shifted warm starts that follow need far fewer iterations.
  EXPECT_LT(warm_iterations, 0.5 * record.stats[0].iterations);
  std::cout << "[cart-pole MPC] cold " << record.stats[0].iterations << " iterations, warm mean "
            << warm_iterations << "; final state " << x_end.transpose() << "\n";
}

}  // namespace
