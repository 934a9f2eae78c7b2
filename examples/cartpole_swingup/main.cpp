// Cart-pole swing-up by direct multiple shooting: first solved open loop (hanging to upright with
// |F| <= 15 N, the inputs replayed on the CVODE-integrated plant), then run as warm-started
// nonlinear MPC in octane's closed-loop harness. Prints both results.
//
//   cartpole_swingup [--intervals 50] [--mpc-horizon 40] [--duration 4] [--integrator rk4|cvodes]
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "octane/core/reference.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/experiments/harness/simulated_plant.hpp"
#include "octane/core/rk4.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_controller.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/models/simple/cart_pole.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace {

constexpr double kDt = 0.05;     // s, shooting interval and MPC sample
constexpr double kForce = 15.0;  // N, force limit

void addSwingUpTerms(octane::OptimalControlProblem& ocp) {
  ocp.addStageCost(std::make_unique<octane::QuadraticStateCost>(
      "state", Eigen::Vector4d(1.0, 5.0, 0.1, 0.1).asDiagonal().toDenseMatrix(), 1));
  ocp.addStageCost(
      std::make_unique<octane::QuadraticInputCost>("force", 4, octane::Matrix::Identity(1, 1)),
      0.01);
  ocp.addStageConstraint(std::make_unique<octane::InputBounds>(
      "force limit", 4, octane::Vector::Constant(1, -kForce), octane::Vector::Constant(1, kForce)));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cart-pole swing-up: open loop, then MPC in the closed-loop harness"};
  int intervals = 50;
  int mpc_horizon = 40;
  double duration = 4.0;
  std::string integrator = "rk4";
  app.add_option("--intervals", intervals, "open-loop shooting intervals (0.05 s each)")
      ->check(CLI::PositiveNumber);
  app.add_option("--mpc-horizon", mpc_horizon, "MPC horizon in samples")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "closed-loop duration [s] (0: skip MPC)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--integrator", integrator, "rk4 or cvodes")
      ->check(CLI::IsMember({"rk4", "cvodes"}));
  CLI11_PARSE(app, argc, argv);
  try {
    const Eigen::Vector4d hanging(0.0, std::numbers::pi, 0.0, 0.0);
    octane::models::CartPole model;
    octane::formulations::MultipleShootingSettings shooting;
    octane::solvers::CvodeSettings cvodes;
    cvodes.rtol = 1e-8;
    cvodes.atol = 1e-10;
    const octane::IntegratorFactory shooting_integrator =
        integrator == "cvodes" ? octane::solvers::cvodesIntegrator(cvodes)
                               : octane::rk4Integrator({.substeps = 2});

    // Open loop: reach upright at the end of the horizon.
    octane::OptimalControlProblem ocp(model, intervals, kDt);
    addSwingUpTerms(ocp);
    ocp.addTerminalConstraint(std::make_unique<octane::StateBounds>(
        "upright", octane::Vector::Zero(4), octane::Vector::Zero(4), 1));
    octane::formulations::MultipleShootingNlp nlp(ocp, shooting, shooting_integrator);
    nlp.setInitialState(hanging);
    nlp.setInitialGuessBySimulation(octane::Matrix::Zero(1, intervals));
    octane::solvers::IpoptSolver ipopt;
    const auto r = ipopt.solve(nlp);
    const octane::Matrix U = nlp.inputs(r.x);
    octane::experiments::SimulatedPlant plant(model);
    octane::Vector x = hanging;
    plant.reset(0.0, x);
    for (int k = 0; k < intervals; ++k) plant.step(kDt * k, kDt, x, U.col(k));
    std::printf("open loop (N = %d, %s): %s, %d iterations, %.3f s, max |F| = %.2f N\n", intervals,
                integrator.c_str(), r.solver_status.c_str(), r.iterations, r.timing.total,
                U.cwiseAbs().maxCoeff());
    std::printf(
        "  plant state after replaying the inputs: p = %.4f m, theta = %.4f rad, |x| = %.4f\n",
        x[0], x[1], x.norm());
    if (r.status != octane::SolveStatus::Success) return 2;
    if (duration == 0.0) return 0;

    // Closed loop: MPC with a terminal cost instead of the terminal constraint.
    octane::OptimalControlProblem mpc_ocp(model, mpc_horizon, kDt);
    addSwingUpTerms(mpc_ocp);
    mpc_ocp.addTerminalCost(std::make_unique<octane::QuadraticStateCost>(
        "terminal", 100.0 * octane::Matrix::Identity(4, 4), 1));
    octane::formulations::MultipleShootingMpcSettings mpc_settings;
    mpc_settings.shooting = shooting;
    auto ipopt_mpc =
        octane::solvers::makeIpoptMpcSolvers();  // tol 1e-6, 200 iterations, warm mu 1e-6
    octane::formulations::MultipleShootingController mpc(
        "multiple-shooting MPC (" + model.name() + ")", mpc_ocp, std::move(ipopt_mpc.cold),
        mpc_settings, shooting_integrator, std::move(ipopt_mpc.warm));
    octane::ConstantReference reference(octane::Vector::Zero(4), octane::Vector::Zero(1));
    octane::experiments::RunSettings run;
    run.duration = duration;
    run.dt = kDt;
    run.x0 = hanging;
    const auto record = octane::experiments::runClosedLoop(plant, mpc, reference, run);
    const octane::Vector x_end = record.x.col(record.x.cols() - 1);
    int failures = 0;
    double warm_iterations = 0.0, total_time = 0.0;
    for (std::size_t k = 0; k < record.stats.size(); ++k) {
      if (record.stats[k].status != octane::SolveStatus::Success) ++failures;
      if (k > 0) warm_iterations += record.stats[k].iterations;
      total_time += record.compute_time[static_cast<Eigen::Index>(k)];
    }
    if (record.stats.size() > 1) warm_iterations /= static_cast<double>(record.stats.size() - 1);
    std::printf(
        "MPC (horizon %d, %.2f s): %zu samples, %d failed solves, cold %d iterations, warm "
        "mean %.1f, mean solve %.4f s\n",
        mpc_horizon, duration, record.stats.size(), failures, record.stats[0].iterations,
        warm_iterations, total_time / static_cast<double>(record.stats.size()));
    std::printf(
        "  final state: p = %.4f m, theta = %.4f rad, p' = %.4f, theta' = %.4f; max |F| = %.2f N\n",
        x_end[0], x_end[1], x_end[2], x_end[3], record.u.cwiseAbs().maxCoeff());
    return failures == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cartpole_swingup: %s\n", e.what());
    return 1;
  }
}
