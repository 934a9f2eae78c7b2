// Direct multiple shooting (DMS-Ipopt) on the paper's rover system (docs/dms_rover.md): the
// qLPV-NMPC's cost (docs/system.md eq 33) solved open loop at the reference's initial state (the
// nominal grasp configuration at rest, t = 0) for each horizon, by CVODES with forward
// sensitivities and by RK4 as a cross-check; then the same cost evaluated on the OCA-box
// allocation's and the qLPV-NMPC's first-sample plans, simulated on the nonlinear model; then,
// optionally, a piece of the paper scenario in closed loop.
//
//   rover_dms [--intervals 10,20] [--integrator both|cvodes|rk4] [--rk4-substeps 2]
//             [--rtol 1e-8] [--tolerance 1e-8] [--hessian fd|gn|lbfgs] [--closed-loop 0]
//             [--closed-loop-horizon 10]   (the closed loop uses CVODES unless --integrator rk4)
//             [--start-time 0] [--start-state RUN/trajectory.csv]
//             [--method adams|bdf] [--corrector fixed_point|newton] [--no-sensitivity-error-control]
//             [--sensitivity-rtol 1e-6]   (0: the state's tolerances)
//             [--threads 1] [--warm-start-mu 1e-9]   (CVODES and Ipopt: RoverDmsSettings' defaults)
//             [--check-sensitivities]   (CVODES' S at the optimum's nodes against a tight
//                                        integration and its finite differences)
// The open-loop solves start at --start-time from the reference there, or from the state that a
// run's trajectory.csv (octane run's output) records at that time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/core/ode.hpp"
#include "octane/core/rk4.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/experiments/harness/simulated_plant.hpp"
#include "octane/experiments/harness/trajectory_file.hpp"
#include "octane/experiments/rover/qlpv_mpc.hpp"
#include "octane/experiments/rover/dms.hpp"
#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/stage1.hpp"
#include "octane/experiments/rover/system.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
namespace of = octane::formulations;
namespace ox = octane::experiments;
using ox::RoverSystem;

// The 40 states that a run's trajectory.csv (columns t, then the states) records at the row whose
// t is nearest to `time`.
Vector stateFromTrajectory(const std::string& path, double time) {
  try {
    return ox::recordedStateAt(path, time, 40);
  } catch (const octane::Error& e) {
    throw octane::Error(std::string("--start-state: ") + e.what());
  }
}

// The OCA-box allocation run over the horizon from x0 at t0 on the plant: its inputs (20 x N).
Matrix ocaBoxInputs(const RoverSystem& model, const ox::RoverReference& reference, const Vector& x0,
                    int N, double dt, double t0) {
  ox::RoverAllocationSettings s;
  s.allocator = ox::RoverAllocator::OcaBox;
  ox::RoverAllocationController oca("OCA-box", model, reference.load(), s);
  octane::experiments::SimulatedPlant plant(model);
  Vector x = x0;
  oca.reset(t0, x);
  plant.reset(t0, x);
  Matrix U(20, N);
  octane::ControllerStats stats;
  for (int k = 0; k < N; ++k) {
    Vector u(20);
    oca.computeInput(t0 + k * dt, x, reference, u, stats);
    U.col(k) = u;
    plant.step(t0 + k * dt, dt, x, u);
  }
  return U;
}

// --sensitivity-rtol: scalar tolerances for the sensitivities' error test (atol = rtol / 100),
// or 0 for the state's tolerances.
void setSensitivityTolerances(octane::solvers::CvodeSettings& s, double rtol) {
  if (rtol > 0.0) {
    s.sensitivity_tolerances = octane::solvers::SensitivityTolerances::Scalar;
    s.sensitivity_rtol = rtol;
    s.sensitivity_atol = rtol / 100.0;
  } else {
    s.sensitivity_tolerances = octane::solvers::SensitivityTolerances::Estimated;
  }
}

// --hessian: lbfgs = Ipopt's limited memory, fd = with the constraints' curvature, gn = without.
void setHessian(of::MultipleShootingSettings& s, const std::string& hessian) {
  s.finite_difference_hessian = hessian != "lbfgs";
  s.constraint_curvature = hessian == "fd";
}

// The DMS objective of inputs U: the trajectory simulated by the NLP's own integrator from x0.
double costOfInputs(of::MultipleShootingNlp& nlp, const Matrix& U) {
  nlp.setInitialGuessBySimulation(U);
  return nlp.objective(nlp.initialGuess());
}

struct Solve {
  octane::NlpResult result;
  double continuity = 0.0;
};

Solve solveOpenLoop(octane::OptimalControlProblem& ocp,
                    const of::MultipleShootingSettings& shooting,
                    const octane::IntegratorFactory& integrator, const Matrix& Y_ref,
                    const Vector& x0, const Matrix& U_guess, double tolerance, const char* label,
                    double* oca_cost) {
  of::MultipleShootingNlp nlp(ocp, shooting, integrator);
  nlp.setReferences(Y_ref, Matrix::Zero(ocp.nu(), 1));
  nlp.setInitialState(x0);
  const double j_oca = costOfInputs(nlp, U_guess);  // also the initial guess
  if (oca_cost != nullptr) *oca_cost = j_oca;
  octane::solvers::IpoptSettings ipopt_settings;
  ipopt_settings.tolerance = tolerance;
  ipopt_settings.max_iterations = 1000;
  octane::solvers::IpoptSolver ipopt(ipopt_settings);
  Solve s;
  s.result = ipopt.solve(nlp);
  const auto& r = s.result;
  s.continuity = r.constraint_violation;
  const auto& e = r.evaluations;
  std::printf("  %-24s %-26s %4d it  J = %.12e  |c| = %.1e\n", label, r.solver_status.c_str(),
              r.iterations, r.objective, r.constraint_violation);
  std::printf(
      "  %-24s time %.2f s: integration %.2f (values %.2f, sensitivities %.2f), other "
      "evaluations %.2f, Ipopt %.2f\n",
      "", r.timing.total, r.timing.integration, e.value_integration_time,
      e.sensitivity_integration_time,
      std::max(0.0, r.timing.function_evaluations + r.timing.derivatives - r.timing.integration),
      r.timing.solver);
  std::fflush(stdout);
  return s;
}

// Sensitivity accuracy at a solution: for each interval k, S = d y_{k+1} / d(y_k, u_k) of the
// integrator under test against (a) a tightly integrated reference (CVODES BDF, Newton, the
// sensitivities in the error test, rtol 1e-12) and (b) central differences of that tight
// integration's values (step 1e-4 scaled by max(1, |v|): truncation and rounding
// both near 1e-8), which checks the reference itself.
// Errors are relative per column, max_ij |S_ij - R_ij| / max(1, max_i |R_ij|).
void checkSensitivities(const RoverSystem& model, const octane::IntegratorFactory& under_test,
                        const Matrix& Y, const Matrix& U, double dt) {
  octane::HeldInputOde ode(model);
  auto test = under_test(ode);
  octane::solvers::CvodeSettings tight;
  tight.method = octane::solvers::CvodeMethod::Bdf;
  tight.corrector = octane::solvers::CvodeCorrector::Newton;
  tight.sensitivity_error_control = true;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  octane::solvers::CvodeIntegrator ref(ode, tight);
  const int nx = 40, nu = 20;
  std::printf(
      "  sensitivities at the solution's nodes (relative column error):\n"
      "  %-9s %-14s %-14s %-14s %-14s %-14s\n",
      "interval", "S_x vs tight", "S_u vs tight", "tight vs FD", "y_{k+1} diff", "steps");
  for (int k = 0; k + 1 < Y.cols(); ++k) {
    Vector x = Y.col(k);
    Matrix Sx(nx, nx), Su(nx, nu), Rx(nx, nx), Ru(nx, nu);
    test->integrateWithSensitivities(0.0, dt, x, U.col(k), Sx, Su);
    Vector xr = Y.col(k);
    ref.integrateWithSensitivities(0.0, dt, xr, U.col(k), Rx, Ru);
    long steps = 0;
    if (auto* cv = dynamic_cast<octane::solvers::CvodeIntegrator*>(test.get())) {
      steps = cv->lastCallStats().steps;
    }
    const Matrix F = octane::flowDifferences(ref, 0.0, dt, Y.col(k), U.col(k), 1e-4);
    Matrix R(nx, nx + nu);
    R << Rx, Ru;
    std::printf("  %-9d %-14.2e %-14.2e %-14.2e %-14.2e %-14ld\n", k,
                octane::columnRelativeDifference(Sx, Rx), octane::columnRelativeDifference(Su, Ru),
                octane::columnRelativeDifference(F, R), (x - xr).cwiseAbs().maxCoeff(), steps);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "DMS-Ipopt on the rover system: open loop, comparison with the qLPV-NMPC, closed loop"};
  std::vector<int> intervals{10, 20};
  std::string integrator = "both";
  int substeps = 2;
  double rtol = 1e-8;
  double tolerance = 1e-8;
  double closed_loop = 0.0;
  int closed_loop_horizon = 10;
  std::string hessian = "gn";
  bool open_loop = true;
  std::string method = "adams";
  // CVODES: RoverDmsSettings::defaultCvodes() unless changed here.
  bool sensitivity_error_control = true;
  std::string corrector = "fixed_point";
  double warm_start_mu = ox::RoverDmsSettings{}.warm_start_mu;
  int threads = 1;
  app.add_option("--intervals", intervals, "horizons N (dt = 0.01 s each)")->delimiter(',');
  app.add_option("--integrator", integrator, "both, cvodes or rk4")
      ->check(CLI::IsMember({"both", "cvodes", "rk4"}));
  app.add_option("--rk4-substeps", substeps, "RK4 steps per interval")->check(CLI::PositiveNumber);
  app.add_option("--rtol", rtol, "CVODES relative tolerance (atol = rtol / 100)")
      ->check(CLI::PositiveNumber);
  app.add_option("--method", method, "CVODES method: adams (non-stiff, the default) or bdf")
      ->check(CLI::IsMember({"adams", "bdf"}));
  app.add_option("--corrector", corrector, "CVODES corrector: fixed_point (the default) or newton")
      ->check(CLI::IsMember({"fixed_point", "newton"}));
  app.add_flag("--sensitivity-error-control,!--no-sensitivity-error-control",
               sensitivity_error_control,
               "CVODES: the sensitivities in the error test (the default) or out of it");
  double sensitivity_rtol = ox::RoverDmsSettings::defaultCvodes().sensitivity_rtol;
  app.add_option("--sensitivity-rtol", sensitivity_rtol,
                 "CVODES: the sensitivities' rtol in the error test (atol = rtol / 100); 0: the "
                 "state's tolerances")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "threads integrating the shooting intervals")
      ->check(CLI::PositiveNumber);
  app.add_option("--warm-start-mu", warm_start_mu, "closed loop: Ipopt's mu_init on warm samples")
      ->check(CLI::PositiveNumber);
  app.add_option("--tolerance", tolerance, "Ipopt tol")->check(CLI::PositiveNumber);
  app.add_option("--hessian", hessian,
                 "lbfgs (Ipopt's limited-memory), fd (exact cost blocks, central differences of "
                 "the sensitivities) or gn (Gauss-Newton: the cost blocks alone)")
      ->check(CLI::IsMember({"lbfgs", "fd", "gn"}));
  app.add_flag("!--no-open-loop", open_loop, "skip the open-loop solves");
  app.add_option("--closed-loop", closed_loop,
                 "closed-loop duration [s] of the paper scenario (0: skip)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--closed-loop-horizon", closed_loop_horizon, "closed-loop N")
      ->check(CLI::PositiveNumber);
  double start_time = 0.0;
  std::string start_state;
  app.add_option("--start-time", start_time, "open loop: start time in the scenario [s]")
      ->check(CLI::NonNegativeNumber);
  app.add_option(
      "--start-state", start_state,
      "open loop: a run's trajectory.csv; its state at --start-time is the initial state "
      "(default: the reference there)");
  bool check_sensitivities = false;
  app.add_flag("--check-sensitivities", check_sensitivities,
               "open loop: the CVODES sensitivities at the optimum's nodes against a tight "
               "integration and against its finite differences");
  CLI11_PARSE(app, argc, argv);
  try {
    const RoverSystem model;
    const ox::RoverReference reference(model);
    Vector x0(40), u_ref(20);
    reference.evaluate(start_time, x0, u_ref);
    if (!start_state.empty()) {
      x0 = stateFromTrajectory(start_state, start_time);
      std::printf("rover DMS: open loop from the state of %s at t = %g s\n", start_state.c_str(),
                  start_time);
    } else {
      std::printf("rover DMS: open loop from the reference at t = %g s%s\n", start_time,
                  start_time == 0.0 ? " (nominal, at rest)" : "");
    }
    std::printf(
        "dt = 0.01 s; "
        "Ipopt %s Hessian, tol %.0e\n",
        hessian == "fd"   ? "finite-difference"
        : hessian == "gn" ? "Gauss-Newton"
                          : "limited-memory",
        tolerance);
    int failures = 0;
    for (const int N : open_loop ? intervals : std::vector<int>{}) {
      if (N < 1) throw octane::Error("--intervals: expected horizons >= 1");
      ox::RoverQlpvMpcSettings qlpv_settings;  // the qLPV-NMPC's defaults at this horizon
      qlpv_settings.problem.horizon = N;
      const auto cost = qlpv_settings.problem;
      auto ocp = ox::makeRoverProblem(model, cost);
      Matrix Y(40, N + 1);
      for (int k = 0; k <= N; ++k) reference.evaluate(start_time + k * cost.dt, Y.col(k), u_ref);
      const Matrix U_zero = Matrix::Zero(20, 1);  // the input reference

      const Matrix U_oca = ocaBoxInputs(model, reference, x0, N, cost.dt, start_time);
      std::printf(
          "N = %d (the qLPV-NMPC's defaults: K = %.0e positions, %.0e velocities; H = "
          "diag(%g...); terminal_scale %g)\n",
          N, cost.tracking.joint_position, cost.tracking.joint_velocity, cost.effort.contact_moment,
          cost.terminal_scale);
      std::fflush(stdout);
      double j_cvodes = 0.0, j_rk4 = 0.0, j_oca = 0.0;
      of::MultipleShootingSettings cv;
      octane::solvers::CvodeSettings cvodes;
      cvodes = ox::RoverDmsSettings::defaultCvodes();
      cvodes.rtol = rtol;
      cvodes.atol = rtol / 100.0;
      cvodes.method =
          method == "bdf" ? octane::solvers::CvodeMethod::Bdf : octane::solvers::CvodeMethod::Adams;
      cvodes.sensitivity_error_control = sensitivity_error_control;
      setSensitivityTolerances(cvodes, sensitivity_rtol);
      cvodes.corrector = corrector == "newton" ? octane::solvers::CvodeCorrector::Newton
                                               : octane::solvers::CvodeCorrector::FixedPoint;
      const octane::IntegratorFactory cv_integrator = octane::solvers::cvodesIntegrator(cvodes);
      setHessian(cv, hessian);
      of::MultipleShootingSettings rk;
      const octane::IntegratorFactory rk_integrator = octane::rk4Integrator({.substeps = substeps});
      setHessian(rk, hessian);
      Matrix U_opt;
      if (integrator != "rk4") {
        const Solve s = solveOpenLoop(*ocp, cv, cv_integrator, Y, x0, U_oca, tolerance,
                                      method == "bdf" ? "CVODES (BDF)" : "CVODES (Adams)", &j_oca);
        if (s.result.status != octane::SolveStatus::Success) ++failures;
        j_cvodes = s.result.objective;
        of::MultipleShootingNlp probe(*ocp, cv, cv_integrator);
        U_opt = probe.inputs(s.result.x);
        if (check_sensitivities) {
          checkSensitivities(model, cv_integrator, probe.states(s.result.x), U_opt, cost.dt);
        }
      }
      if (integrator != "cvodes") {
        char label[64];
        std::snprintf(label, sizeof label, "RK4 (%d substeps)", substeps);
        const Solve s = solveOpenLoop(*ocp, rk, rk_integrator, Y, x0, U_oca, tolerance, label,
                                      integrator == "rk4" ? &j_oca : nullptr);
        if (s.result.status != octane::SolveStatus::Success) ++failures;
        j_rk4 = s.result.objective;
        of::MultipleShootingNlp probe(*ocp, rk, rk_integrator);
        const Matrix U_rk4 = probe.inputs(s.result.x);
        if (U_opt.size() == 0) U_opt = U_rk4;
        if (integrator == "both") {
          // RK4's own error at its optimum: its inputs re-integrated by CVODES.
          of::MultipleShootingNlp replay(*ocp, cv, cv_integrator);
          replay.setReferences(Y, U_zero);
          replay.setInitialState(x0);
          const double j_replay = costOfInputs(replay, U_rk4);
          std::printf(
              "  RK4 optimum's inputs integrated by CVODES: J = %.9e (relative change "
              "%.2e: RK4's discretisation error in J)\n",
              j_replay, std::abs(j_replay - j_rk4) / std::abs(j_rk4));
        }
      }
      const double j_ref = integrator == "rk4" ? j_rk4 : j_cvodes;
      if (integrator == "both") {
        std::printf("  RK4 vs CVODES optimum: relative difference %.2e\n",
                    std::abs(j_rk4 - j_cvodes) / std::max(1.0, std::abs(j_cvodes)));
      }
      std::printf("  OCA-box inputs simulated: J = %.9e (%.4fx the DMS optimum)\n", j_oca,
                  j_oca / j_ref);

      // The qLPV-NMPC's first-sample plan, replayed on the nonlinear model.
      ox::RoverQlpvMpcController qlpv("NMPC", model, reference, qlpv_settings);
      qlpv.reset(start_time, x0);
      Vector u(20);
      octane::ControllerStats stats;
      const auto t0 = std::chrono::steady_clock::now();
      qlpv.computeInput(start_time, x0, reference, u, stats);
      const double t_qlpv =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const Matrix U_qlpv = qlpv.predictedInputs();
      of::MultipleShootingNlp eval(*ocp, integrator == "rk4" ? rk : cv,
                                   integrator == "rk4" ? rk_integrator : cv_integrator);
      eval.setReferences(Y, U_zero);
      eval.setInitialState(x0);
      const double j_qlpv = costOfInputs(eval, U_qlpv);
      std::printf(
          "  qLPV-NMPC plan (%s, %d QPs, %.3f s) simulated: J = %.9e (the DMS optimum "
          "times 1 %+.2e); first input differs by %.3e (inf-norm, N m / N)\n",
          octane::toString(stats.status).data(), qlpv.schedulingIterations(), t_qlpv, j_qlpv,
          j_qlpv / j_ref - 1.0, (U_qlpv.col(0) - U_opt.col(0)).cwiseAbs().maxCoeff());
    }

    if (closed_loop > 0.0) {
      ox::RoverDmsSettings s;
      s.cost.horizon = closed_loop_horizon;
      octane::solvers::CvodeSettings cvodes;
      cvodes = ox::RoverDmsSettings::defaultCvodes();
      cvodes.rtol = rtol;
      cvodes.atol = rtol / 100.0;
      cvodes.method =
          method == "bdf" ? octane::solvers::CvodeMethod::Bdf : octane::solvers::CvodeMethod::Adams;
      cvodes.sensitivity_error_control = sensitivity_error_control;
      setSensitivityTolerances(cvodes, sensitivity_rtol);
      cvodes.corrector = corrector == "newton" ? octane::solvers::CvodeCorrector::Newton
                                               : octane::solvers::CvodeCorrector::FixedPoint;
      s.integrator = octane::solvers::cvodesIntegrator(cvodes);
      s.tolerance = tolerance;
      s.warm_start_mu = warm_start_mu;
      s.mpc.shooting.threads = threads;
      setHessian(s.mpc.shooting, hessian);
      if (integrator == "rk4") s.integrator = octane::rk4Integrator({.substeps = substeps});
      ox::RoverDmsController dms("DMS", model, s);
      octane::experiments::SimulatedPlant plant(model);
      octane::experiments::RunSettings run;
      run.duration = closed_loop;
      run.dt = s.cost.dt;
      run.x0 = x0;
      const auto record = octane::experiments::runClosedLoop(plant, dms, reference, run);
      int failed = 0, iterations = 0;
      for (const auto& st : record.stats) {
        if (st.status != octane::SolveStatus::Success) ++failed;
        iterations += st.iterations;
      }
      Vector times = record.compute_time;
      std::sort(times.data(), times.data() + times.size());
      const Vector err =
          (record.x.col(record.x.cols() - 1) - record.x_ref.col(record.x_ref.cols() - 1));
      std::printf(
          "closed loop (%s) N = %d over %.2f s: %d samples, %d not Success, cold %d iterations, "
          "mean %.1f; compute total %.1f s, median %.3f s, max %.3f s; final |y - y_r|_inf "
          "= %.2e\n",
          integrator == "rk4" ? "RK4" : "CVODES", closed_loop_horizon, closed_loop, record.steps(),
          failed, record.stats[0].iterations, static_cast<double>(iterations) / record.steps(),
          record.compute_time.sum(), times[times.size() / 2], times[times.size() - 1],
          err.cwiseAbs().maxCoeff());
      if (failed > 0) ++failures;
    }
    return failures == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rover_dms: %s\n", e.what());
    return 1;
  }
}
