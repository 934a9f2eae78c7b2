#pragma once
// The convergence study shared by the COPS validation examples (goddard_rocket, robot_arm): solve
// the problem by direct multiple shooting and Ipopt at a sequence of grid sizes and print the
// optimum against the published COPS 3.0 value with the relative error, which shrinks as N grows.
//
//   <example> [--intervals 50,100,200] [--integrator rk4|cvodes] [--substeps 1] [--rtol 1e-10]
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "octane/core/error.hpp"
#include "octane/core/rk4.hpp"
#include "octane/formulations/multiple_shooting/multiple_shooting_nlp.hpp"
#include "octane/models/validation/validation_problems.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace examples {

/// Runs the study for `make_problem(N)`; returns the process exit code (0 all solved, 1 bad
/// input, 2 a solve failed).
template <class MakeProblem>
int runConvergenceStudy(int argc, char** argv, const char* program, const char* title,
                        MakeProblem make_problem) {
  CLI::App app{title};
  std::vector<int> intervals{50, 100, 200};
  std::string integrator = "rk4";
  int substeps = 1;
  double rtol = 1e-10;
  app.add_option("--intervals", intervals, "shooting intervals N, one solve each")->delimiter(',');
  app.add_option("--integrator", integrator, "rk4 or cvodes")
      ->check(CLI::IsMember({"rk4", "cvodes"}));
  app.add_option("--substeps", substeps, "RK4 steps per interval")->check(CLI::PositiveNumber);
  app.add_option("--rtol", rtol, "CVODES relative tolerance")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("%6s %14s %12s %14s %6s %10s\n", "N", "value", "published", "rel. error", "iter",
                "time [s]");
    bool all_solved = true;
    for (int N : intervals) {
      const auto problem = make_problem(N);
      octane::formulations::MultipleShootingSettings settings;
      octane::solvers::CvodeSettings cvodes;
      cvodes.rtol = rtol;
      cvodes.method = octane::solvers::CvodeMethod::Adams;
      settings.free_final_time = true;
      settings.final_time_weight = problem.final_time_weight;
      settings.min_final_time = problem.min_final_time;
      settings.max_final_time = problem.max_final_time;
      settings.initial_final_time = problem.T_guess;
      octane::formulations::MultipleShootingNlp nlp(
          *problem.ocp, settings,
          integrator == "cvodes" ? octane::solvers::cvodesIntegrator(cvodes)
                                 : octane::rk4Integrator({.substeps = substeps}));
      nlp.setInitialState(problem.x0);
      nlp.setInitialTrajectory(problem.X_guess, problem.U_guess, problem.T_guess);
      octane::solvers::IpoptSolver ipopt;
      const auto r = ipopt.solve(nlp);
      const double value = problem.reportedValue(r.objective, nlp.finalTime(r.x));
      const double error = std::abs(value - problem.published_value) / problem.published_value;
      std::printf("%6d %14.8f %12.5f %14.3e %6d %10.3f  %s\n", N, value, problem.published_value,
                  error, r.iterations, r.timing.total,
                  r.status == octane::SolveStatus::Success ? "" : r.solver_status.c_str());
      all_solved = all_solved && r.status == octane::SolveStatus::Success;
    }
    std::printf("(%s published by COPS 3.0 at nh = %d)\n", make_problem(1).quantity.c_str(),
                make_problem(1).published_intervals);
    return all_solved ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 1;
  }
}

}  // namespace examples
