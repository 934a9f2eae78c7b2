// DMS-Ipopt on the rover system (octane/experiments/rover/dms.hpp): the contact-wrench cost's
// derivatives, the problem builder, a small open-loop solve against the OCA-box allocation's
// trajectory, the MPC controller, bad input, and a dumped sample's replay.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "octane/core/error.hpp"
#include "octane/core/finite_difference.hpp"
#include "octane/core/ode.hpp"
#include "octane/core/rk4.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/simulated_plant.hpp"
#include "octane/experiments/rover/dms.hpp"
#include "octane/experiments/rover/qlpv_mpc.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/records/replay.hpp"
#include "octane/experiments/rover/registry.hpp"
#include "octane/experiments/rover/allocation.hpp"
#include "octane/experiments/rover/stage1.hpp"
#include "octane/experiments/harness/trajectory_file.hpp"
#include "octane/solvers/ipopt/ipopt_solver.hpp"
#include "octane/testing/allocation_counter.hpp"

namespace {

using octane::Matrix;
using octane::Vector;
namespace of = octane::formulations;
namespace ox = octane::experiments;
using ox::RoverSystem;

const RoverSystem& model() {
  static const RoverSystem m;
  return m;
}

const ox::RoverReference& reference() {
  static const ox::RoverReference r(model());
  return r;
}

// A state off the nominal one, moving, and an input near the holding torques.
void genericPoint(Vector& y, Vector& u) {
  y = model().nominalState();
  y.head(20) += 0.02 * Vector::LinSpaced(20, -1.0, 1.0);
  y.tail(20) = 0.1 * Vector::LinSpaced(20, 1.0, -0.5);
  u = Vector::Zero(20);
  const double hold[7] = {0, 17, -225, -89, -18, 11, 0};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 7; ++j) u(ox::RoverSystem::jointTorque(i, j)) = hold[j] + 3.0 * (j - 3);
  }
  u.segment<3>(0) << 5.0, -3.0, 1.0;
  u.segment<3>(10) << -2.0, 4.0, -1.5;
}

Matrix contactWeight() {
  Vector w(12);
  w << 100, 100, 100, 10, 10, 10, 50, 50, 50, 1, 2, 3;
  return w.asDiagonal();
}

TEST(RoverContactWrenchCost, ValueIsHalfTheWeightedSquareOfTheModelsContactWrenches) {
  Vector y, u;
  genericPoint(y, u);
  const Matrix W = contactWeight();
  ox::RoverContactWrenchCost cost("contact", model(), W);
  auto d = cost.makeWorkspace();
  const Vector none = Vector::Zero(40), none_u = Vector::Zero(20);
  cost.calc(y, u, none, none_u, *d);
  auto md = model().makeData();
  model().calc(y, u, *md);
  const Vector Q = md->terms.Q;
  EXPECT_GT(Q.norm(), 1.0);
  EXPECT_NEAR(d->value, 0.5 * Q.dot(W * Q), 1e-9 * d->value);
}

TEST(RoverContactWrenchCost, GradientMatchesCentralDifferencesAtAGenericPoint) {
  Vector y, u;
  genericPoint(y, u);
  ox::RoverContactWrenchCost cost("contact", model(), contactWeight());
  auto d = cost.makeWorkspace();
  auto probe = cost.makeWorkspace();
  const Vector ry = Vector::Zero(40), ru = Vector::Zero(20);
  cost.calcDiff(y, u, ry, ru, *d);
  auto value = [&](const Vector& yy, const Vector& uu) {
    cost.calc(yy, uu, ry, ru, *probe);
    return probe->value;
  };
  const double scale = std::max(1.0, d->lx.cwiseAbs().maxCoeff());
  for (int i = 0; i < 40; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(y(i)));
    Vector yp = y, ym = y;
    yp(i) += h;
    ym(i) -= h;
    EXPECT_NEAR(d->lx(i), (value(yp, u) - value(ym, u)) / (2 * h), 1e-5 * scale)
        << "lx(" << i << ")";
  }
  for (int i = 0; i < 20; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(u(i)));
    Vector up = u, um = u;
    up(i) += h;
    um(i) -= h;
    EXPECT_NEAR(d->lu(i), (value(y, up) - value(y, um)) / (2 * h), 1e-5 * scale)
        << "lu(" << i << ")";
  }
  // luu is exact (Q is affine in u): compare with differences of lu.
  for (int i = 0; i < 20; ++i) {
    const double h = 1e-4;
    Vector up = u, um = u;
    up(i) += h;
    um(i) -= h;
    cost.calcDiff(y, up, ry, ru, *probe);
    const Vector lp = probe->lu;
    cost.calcDiff(y, um, ry, ru, *probe);
    const Vector col = (lp - probe->lu) / (2 * h);
    EXPECT_LT((d->luu.col(i) - col).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, col.norm()));
  }
}

// Where Q(y, u) = 0 the Gauss-Newton Hessian is the exact one, so checkDerivatives (gradient and
// Hessian blocks) must pass in full.
TEST(RoverContactWrenchCost, CheckDerivativesPassesWhereTheWrenchesVanish) {
  Vector y, u;
  genericPoint(y, u);
  auto md = model().makeData();
  model().calcDiff(y, u, *md);
  const Matrix dQ_du = md->dQ_du;
  u -= dQ_du.completeOrthogonalDecomposition().solve(Vector(md->terms.Q));  // Q affine in u
  model().calc(y, u, *md);
  ASSERT_LT(md->terms.Q.norm(), 1e-8);
  // checkDerivatives' tolerance is absolute below 1 and the gradient vanishes here, so the
  // weight is scaled down (max entry 1) until the central differences' truncation error, which
  // grows with W, is below it: at W's full scale it was 4e-5 on lx.
  ox::RoverContactWrenchCost cost("contact", model(), 1e-2 * contactWeight());
  const auto check = octane::checkDerivatives(cost, y, u, Vector::Zero(40), Vector::Zero(20));
  EXPECT_TRUE(check.passed) << check.worst;
}

TEST(RoverContactWrenchCost, CalcDiffDoesNotAllocate) {
  Vector y, u;
  genericPoint(y, u);
  ox::RoverContactWrenchCost cost("contact", model(), contactWeight());
  auto d = cost.makeWorkspace();
  const Vector ry = Vector::Zero(40), ru = Vector::Zero(20);
  cost.calcDiff(y, u, ry, ru, *d);
  octane::testing::AllocationCounter counter;
  cost.calc(y, u, ry, ru, *d);
  cost.calcDiff(y, u, ry, ru, *d);
  EXPECT_EQ(counter.allocations(), 0);
}

TEST(RoverContactWrenchCost, RejectsABadWeight) {
  EXPECT_THROW(ox::RoverContactWrenchCost("c", model(), Matrix::Identity(6, 6)), octane::Error);
  Matrix W = Matrix::Identity(12, 12);
  W(0, 0) = -1.0;
  EXPECT_THROW(ox::RoverContactWrenchCost("c", model(), W), octane::Error);
  W = Matrix::Identity(12, 12);
  W(0, 1) = 0.5;
  EXPECT_THROW(ox::RoverContactWrenchCost("c", model(), W), octane::Error);
  W = Matrix::Identity(12, 12);
  W(3, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ox::RoverContactWrenchCost("c", model(), W), octane::Error);
}

TEST(RoverDmsProblem, HasTheQlpvCostTermsAndLimits) {
  ox::RoverQlpvMpcSettings q;
  q.problem.horizon = 4;
  q.problem.terminal_scale = 3.0;
  q.problem.effort.rover_force = 2.0;
  q.problem.effort.joint[2] = 5.0;
  q.problem.wheel_torque_limit = 7.0;
  const auto s = q.problem;
  EXPECT_EQ(s.horizon, 4);
  auto ocp = ox::makeRoverProblem(model(), s);
  EXPECT_EQ(ocp->horizon(), 4);
  EXPECT_DOUBLE_EQ(ocp->dt(), 0.01);
  ASSERT_EQ(ocp->stageCost().size(), 3u);
  const auto& tracking = dynamic_cast<const octane::QuadraticStateCost&>(ocp->stageCost().term(0));
  EXPECT_TRUE(tracking.weight().diagonal().isApprox(q.problem.tracking.diagonal()));
  const auto& effort = dynamic_cast<const octane::QuadraticInputCost&>(ocp->stageCost().term(1));
  EXPECT_DOUBLE_EQ(effort.weight()(0, 0), 2.0);    // F_x of M_L
  EXPECT_DOUBLE_EQ(effort.weight()(2, 2), 1.0);    // M_z of M_L
  EXPECT_DOUBLE_EQ(effort.weight()(5, 5), 5.0);    // tau_L joint 3
  EXPECT_DOUBLE_EQ(effort.weight()(15, 15), 5.0);  // tau_R joint 3
  EXPECT_NO_THROW((void)dynamic_cast<const ox::RoverContactWrenchCost&>(ocp->stageCost().term(2)));
  ASSERT_EQ(ocp->terminalCost().size(), 1u);
  EXPECT_DOUBLE_EQ(ocp->terminalCost().weight(0), 3.0);

  ASSERT_EQ(ocp->stageConstraints().size(), 2u);
  const auto& bounds = *ocp->stageConstraints()[0];
  EXPECT_EQ(bounds.kind(), octane::ConstraintKind::InputBounds);
  EXPECT_DOUBLE_EQ(bounds.upper()(3), 300.0);    // tau_L joint 1: the model's limit
  EXPECT_DOUBLE_EQ(bounds.lower()(19), -100.0);  // tau_R joint 7
  EXPECT_TRUE(std::isinf(bounds.upper()(0)));    // rover wrenches: bounded through the wheels
  const auto& wheels = *ocp->stageConstraints()[1];
  EXPECT_EQ(wheels.kind(), octane::ConstraintKind::Linear);
  EXPECT_DOUBLE_EQ(wheels.upper()(0), 7.0);
  Vector y, u;
  genericPoint(y, u);
  auto cd = wheels.makeWorkspace();
  wheels.calc(y, u, *cd);
  Vector torques(8);
  model().wheelTorques(u, torques);
  EXPECT_LT((cd->g - torques).cwiseAbs().maxCoeff(), 1e-12);
}

// The defaults of the two NMPCs of the paper comparison describe one problem: DMS-10's settings
// are the qLPV-NMPC's at N = 10, field by field (the terminal weight was 1 K for DMS and 100 K for
// the qLPV-NMPC, so paper_dms.toml's two controllers minimised different costs). The experiment
// file's types agree too.
TEST(RoverDmsProblem, DefaultsAreTheQlpvNmpcsAtTheSameHorizon) {
  ox::RoverQlpvMpcSettings q;
  q.problem.horizon = 10;
  const ox::RoverProblemSettings a = q.problem;
  const ox::RoverProblemSettings b = ox::RoverDmsSettings{}.cost;
  EXPECT_EQ(b.horizon, a.horizon);
  EXPECT_EQ(b.dt, a.dt);
  EXPECT_EQ(b.terminal_scale, a.terminal_scale);
  EXPECT_EQ(b.tracking.diagonal(), a.tracking.diagonal());
  EXPECT_EQ(b.effort.contact_moment, a.effort.contact_moment);
  EXPECT_EQ(b.effort.contact_force, a.effort.contact_force);
  EXPECT_EQ(b.effort.rover_force, a.effort.rover_force);
  EXPECT_EQ(b.effort.rover_moment, a.effort.rover_moment);
  EXPECT_EQ(b.effort.joint, a.effort.joint);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(std::isnan(b.joint_torque_limit[j]), std::isnan(a.joint_torque_limit[j]));
    if (!std::isnan(a.joint_torque_limit[j])) {
      EXPECT_EQ(b.joint_torque_limit[j], a.joint_torque_limit[j]);
    }
  }
  EXPECT_EQ(std::isnan(b.wheel_torque_limit), std::isnan(a.wheel_torque_limit));
}

// The OCA-box allocation over the horizon from x0 on the plant: its inputs.
Matrix ocaBoxInputs(const Vector& x0, int N, double dt) {
  ox::RoverAllocationSettings s;
  s.allocator = ox::RoverAllocator::OcaBox;
  ox::RoverAllocationController oca("OCA-box", model(), reference().load(), s);
  octane::experiments::SimulatedPlant plant(model());
  Vector x = x0, u(20);
  oca.reset(0.0, x);
  plant.reset(0.0, x);
  Matrix U(20, N);
  octane::ControllerStats stats;
  for (int k = 0; k < N; ++k) {
    oca.computeInput(k * dt, x, reference(), u, stats);
    U.col(k) = u;
    plant.step(k * dt, dt, x, u);
  }
  return U;
}

// RK4 here keeps the test at a few seconds: with CVODES the finite-difference Hessian costs 120
// sensitivity integrations per interval and iteration (minutes); CVODES is checked on the cost.
TEST(RoverDms, OpenLoopSolveBeatsTheOcaBoxTrajectory) {
  constexpr int N = 3;
  ox::RoverProblemSettings s = ox::RoverDmsSettings{}.cost;
  s.horizon = N;
  auto ocp = ox::makeRoverProblem(model(), s);
  Vector x0(40), u_ref(20);
  Matrix Y(40, N + 1);
  for (int k = 0; k <= N; ++k) reference().evaluate(k * s.dt, Y.col(k), u_ref);
  x0 = Y.col(0);
  const Matrix U_zero = Matrix::Zero(20, 1);
  of::MultipleShootingSettings shooting;
  const octane::IntegratorFactory rk4 = octane::rk4Integrator({.substeps = 2});
  of::MultipleShootingNlp nlp(*ocp, shooting, rk4);
  nlp.setReferences(Y, U_zero);
  nlp.setInitialState(x0);
  const Matrix U_oca = ocaBoxInputs(x0, N, s.dt);
  nlp.setInitialGuessBySimulation(U_oca);
  const double j_oca = nlp.objective(nlp.initialGuess());

  // The controller's default integrator (CVODES) gives the same cost for the same inputs.
  of::MultipleShootingNlp cvodes(*ocp, ox::RoverDmsSettings{}.mpc.shooting,
                                 ox::RoverDmsSettings::defaultIntegrator());
  ASSERT_EQ(cvodes.integrator().name(), "cvodes");
  cvodes.setReferences(Y, U_zero);
  cvodes.setInitialState(x0);
  cvodes.setInitialGuessBySimulation(U_oca);
  EXPECT_NEAR(cvodes.objective(cvodes.initialGuess()), j_oca, 1e-6 * j_oca);

  octane::solvers::IpoptSettings is;
  is.tolerance = 1e-8;
  octane::solvers::IpoptSolver ipopt(is);
  const auto r = ipopt.solve(nlp);
  ASSERT_EQ(r.status, octane::SolveStatus::Success) << r.solver_status << " " << r.worst_violation;
  EXPECT_LT(r.constraint_violation, 1e-8);
  // Continuity from the result itself, not only Ipopt's report.
  Vector g(nlp.m());
  nlp.constraints(r.x, g);
  for (int k = 0; k < N; ++k) {
    const int row = k * (8 + 40) + 8;  // 8 wheel rows, then 40 continuity rows per node
    EXPECT_LT(g.segment(row, 40).cwiseAbs().maxCoeff(), 1e-8) << "node " << k;
  }
  EXPECT_LT(r.objective, j_oca);
  // The Gauss-Newton Hessian (cost blocks only) reaches the same optimum.
  {
    of::MultipleShootingSettings gn = shooting;
    gn.constraint_curvature = false;
    of::MultipleShootingNlp gn_nlp(*ocp, gn, rk4);
    gn_nlp.setReferences(Y, U_zero);
    gn_nlp.setInitialState(x0);
    gn_nlp.setInitialGuessBySimulation(U_oca);
    const auto rg = ipopt.solve(gn_nlp);
    ASSERT_EQ(rg.status, octane::SolveStatus::Success) << rg.solver_status;
    EXPECT_NEAR(rg.objective, r.objective, 1e-9 * r.objective);
    EXPECT_LT((gn_nlp.inputs(rg.x) - nlp.inputs(r.x)).cwiseAbs().maxCoeff(), 1e-4);
  }
  // The limits hold at the optimum.
  const Matrix U = nlp.inputs(r.x);
  for (int k = 0; k < N; ++k) {
    EXPECT_LE(U.col(k).segment<7>(3).cwiseAbs().maxCoeff(), 300.0 + 1e-6);
    Vector torques(8);
    model().wheelTorques(U.col(k), torques);
    EXPECT_LE(torques.cwiseAbs().maxCoeff(), 10.0 + 1e-6);
  }
}

// The controller's CVODES settings against a tightly integrated reference (BDF, Newton, the
// sensitivities in the error test, rtol 1e-11), open loop at N = 3 in the move (t = 1 s). With the
// K = 1e10 tracking weights the optimal cost is sensitive to the integration error: the defaults
// (Adams, fixed-point correctors, sensitivities out of the error test, rtol 1e-8) are closer to the
// reference than the former defaults (BDF, Newton, sensitivities in the error test, same rtol),
// and at rtol 1e-10 the defaults reach the reference's cost to 1e-8 relative (docs/dms_rover.md,
// "Accuracy"). On 2 threads the solve is the same bit for bit.
TEST(RoverDms, DefaultCvodesAgainstATightlyIntegratedOptimum) {
  constexpr int N = 3;
  ox::RoverProblemSettings s = ox::RoverDmsSettings{}.cost;
  s.horizon = N;
  auto ocp = ox::makeRoverProblem(model(), s);
  Vector u_ref(20);
  Matrix Y(40, N + 1);
  for (int k = 0; k <= N; ++k) reference().evaluate(1.0 + k * s.dt, Y.col(k), u_ref);
  const Vector x0 = Y.col(0);
  const Matrix U_oca = ocaBoxInputs(x0, N, s.dt);
  octane::solvers::IpoptSettings is;
  is.tolerance = 1e-8;
  octane::solvers::IpoptSolver ipopt(is);
  auto solve = [&](const octane::solvers::CvodeSettings& cvodes, int threads) {
    of::MultipleShootingSettings shooting = ox::RoverDmsSettings{}.mpc.shooting;
    shooting.threads = threads;
    of::MultipleShootingNlp nlp(*ocp, shooting, octane::solvers::cvodesIntegrator(cvodes));
    nlp.setReferences(Y, Matrix::Zero(20, 1));
    nlp.setInitialState(x0);
    nlp.setInitialGuessBySimulation(U_oca);
    auto r = ipopt.solve(nlp);
    EXPECT_EQ(r.status, octane::SolveStatus::Success) << r.solver_status;
    return std::make_pair(r.objective, Matrix(nlp.inputs(r.x)));
  };
  octane::solvers::CvodeSettings tight;
  tight.rtol = 1e-11;
  tight.atol = 1e-13;
  const auto reference_solve = solve(tight, 1);
  const double j_ref = reference_solve.first;
  octane::solvers::CvodeSettings former;
  former.rtol = 1e-8;
  former.atol = 1e-10;
  const auto fast = solve(ox::RoverDmsSettings::defaultCvodes(), 1);
  const double error = std::abs(fast.first - j_ref) / j_ref;
  const double former_error = std::abs(solve(former, 1).first - j_ref) / j_ref;
  EXPECT_LT(error, former_error);
  EXPECT_LT(error, 1e-6);  // measured 2.4e-7 (the former settings: 1.1e-6)
  octane::solvers::CvodeSettings accurate = ox::RoverDmsSettings::defaultCvodes();
  accurate.rtol = 1e-10;
  accurate.atol = 1e-12;
  const auto exact = solve(accurate, 1);
  EXPECT_NEAR(exact.first, j_ref, 1e-8 * j_ref);  // measured 5.5e-9
  EXPECT_LT((exact.second.col(0) - reference_solve.second.col(0)).cwiseAbs().maxCoeff(), 1e-3);
  const auto parallel = solve(ox::RoverDmsSettings::defaultCvodes(), 2);
  EXPECT_EQ(parallel.first, fast.first);
  EXPECT_EQ(parallel.second, fast.second);
}

TEST(RoverDms, ControllerSolvesOneSample) {
  ox::RoverDmsSettings s;
  s.cost.horizon = 2;
  s.integrator = octane::rk4Integrator({.substeps = 2});  // seconds, not minutes (see above)
  ox::RoverDmsController dms("DMS", model(), s);
  Vector x0(40), u_ref(20), u(20);
  reference().evaluate(0.0, x0, u_ref);
  dms.reset(0.0, x0);
  octane::ControllerStats stats;
  dms.computeInput(0.0, x0, reference(), u, stats);
  EXPECT_EQ(stats.status, octane::SolveStatus::Success);
  EXPECT_GT(stats.iterations, 0);
  EXPECT_GT(stats.timing.integrator, 0.0);
  EXPECT_LT(dms.lastResult().constraint_violation, 1e-8);
  EXPECT_TRUE(u.allFinite());
  EXPECT_LE(u.segment<7>(3).cwiseAbs().maxCoeff(), 300.0 + 1e-6);
}

TEST(RoverDms, BadInputIsReportedByName) {
  auto expectError = [](const ox::RoverProblemSettings& s, const std::string& needle) {
    try {
      (void)ox::makeRoverProblem(model(), s);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const octane::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  ox::RoverProblemSettings s = ox::RoverDmsSettings{}.cost;
  s.horizon = 0;
  expectError(s, "horizon");
  s = {};
  s.dt = -0.01;
  expectError(s, "dt");
  s = {};
  s.terminal_scale = std::numeric_limits<double>::quiet_NaN();
  expectError(s, "terminal_scale");
  s = {};
  s.joint_torque_limit[4] = -1.0;
  expectError(s, "joint_torque_limit[4]");
  s = {};
  s.wheel_torque_limit = 0.0;
  expectError(s, "wheel_torque_limit");
  s = {};
  s.tracking.joint_velocity = -1.0;
  expectError(s, "tracking");
  s = {};
  s.effort.contact_force = 0.0;
  expectError(s, "effort");

  ox::RoverDmsSettings bad;
  bad.tolerance = 0.0;
  EXPECT_THROW(ox::RoverDmsController("DMS", model(), bad), octane::Error);

  ox::RoverProblemSettings ok = ox::RoverDmsSettings{}.cost;
  ok.horizon = 2;
  auto ocp = ox::makeRoverProblem(model(), ok);
  of::MultipleShootingNlp nlp(*ocp, ox::RoverDmsSettings{}.mpc.shooting,
                              ox::RoverDmsSettings::defaultIntegrator());
  Vector x0 = model().nominalState();
  x0(7) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(nlp.setInitialState(x0), octane::Error);
  EXPECT_THROW(nlp.setInitialState(Vector::Zero(39)), octane::Error);
}

}  // namespace

// The rover's DMS controller hands its NLP samples to a dump writer (it wraps the generic
// multiple-shooting controller), and `octane replay` rebuilds it from the dump's experiment text
// and repeats the recorded solve exactly.
TEST(RoverDms, DumpedSampleReplaysExactly) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("octane_rover_dms_dump_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char* config = R"(
[experiment]
name = "rover_dms_dump"
duration = 0.02
dt = 0.01

[model]
type = "rover_system"

[reference]
type = "rover_load"

[dump]
samples = [1]

[[controllers]]
type = "rover_dms"
name = "DMS-2"
horizon = 2
integrator = "rk4"
rk4_substeps = 2
)";
  { std::ofstream(dir / "dms.toml") << config; }
  auto registry = ox::builtinRegistry();
  ox::addRoverTypes(registry);
  ox::Experiment e = ox::loadExperiment(dir / "dms.toml", registry);
  const ox::ExperimentOutput out = ox::runExperiment(e, dir / "results");
  const fs::path file = out.directory / "DMS-2" / "dumps" / "sample_1.json";
  ASSERT_TRUE(fs::exists(file));
  std::string format;
  const ox::NlpDump dump = ox::readNlpDump(ox::readDumpDocument(file, format), file.string());
  EXPECT_EQ(format, ox::kNlpDumpFormat);
  EXPECT_EQ(dump.controller, "DMS-2");
  EXPECT_TRUE(dump.input.warm);
  EXPECT_EQ(dump.status, octane::SolveStatus::Success);
  EXPECT_EQ(dump.input.state.size(), 40);
  const ox::NlpReplayReport report = ox::replayNlp(dump, registry);
  EXPECT_EQ(report.status, octane::SolveStatus::Success);
  EXPECT_EQ(report.iterations, dump.iterations);
  EXPECT_EQ(report.max_difference, 0.0);
  EXPECT_EQ(report.bounds_difference, 0.0);
  fs::remove_all(dir);
}

namespace {

// A state of the paper scenario's DMS-10 closed loop at time t (experiments/rover/data/).
Vector recordedState(double t) {
  return ox::recordedStateAt(
      std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments/rover/data/paper_dms_states.csv", t,
      40);
}

}  // namespace

// The Jacobians DMS hands to Ipopt: the default CVODES settings' sensitivities of one interval at
// the end of the move (recorded state at t = 7.9 s, the holding input of the qLPV-NMPC there)
// against a tightly integrated reference (BDF, Newton, sensitivities in the error test, rtol
// 1e-12), whose own columns are checked against central differences of its values. With the
// sensitivities out of CVODES' error test (the setting that failed 95 of 1000 closed-loop
// samples) S was off by 1.8e-5 here; with the defaults, 4.1e-8 (docs/dms_rover.md, "Accurate
// Jacobians").
TEST(RoverDms, DefaultSensitivitiesMatchATightIntegrationAtTheEndOfTheMove) {
  const Vector x0 = recordedState(7.9);
  ox::RoverQlpvMpcSettings q;
  q.problem.horizon = 10;
  ox::RoverQlpvMpcController qlpv("NMPC-10", model(), reference(), q);
  qlpv.reset(7.9, x0);
  Vector u(20);
  octane::ControllerStats stats;
  qlpv.computeInput(7.9, x0, reference(), u, stats);
  ASSERT_EQ(stats.status, octane::SolveStatus::Success);

  octane::HeldInputOde ode(model());
  auto test = ox::RoverDmsSettings::defaultIntegrator()(ode);
  octane::solvers::CvodeSettings tight;
  tight.sensitivity_error_control = true;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  octane::solvers::CvodeIntegrator ref(ode, tight);
  constexpr double dt = 0.01;
  Vector x = x0, xr = x0;
  Matrix Sx(40, 40), Su(40, 20), Rx(40, 40), Ru(40, 20);
  test->integrateWithSensitivities(0.0, dt, x, u, Sx, Su);
  ref.integrateWithSensitivities(0.0, dt, xr, u, Rx, Ru);
  Matrix S(40, 60), R(40, 60);
  S << Sx, Su;
  R << Rx, Ru;
  const Matrix F = octane::flowDifferences(ref, 0.0, dt, x0, u, 1e-4);  // of the tight values
  std::printf(
      "S against the tight integration: %.3g; the tight one against its differences: "
      "%.3g\n",
      octane::columnRelativeDifference(S, R), octane::columnRelativeDifference(F, R));
  EXPECT_LT(octane::columnRelativeDifference(F, R), 1e-7);  // the reference itself (measured 2e-8)
  EXPECT_LT(octane::columnRelativeDifference(S, R),
            1e-7);  // the default (measured 4.1e-8; out of the test: 1.8e-5)
  EXPECT_LT((x - xr).cwiseAbs().maxCoeff(), 1e-9);
}

// The closed loop where the fast settings failed: DMS-10 with the shipped defaults (CVODES, 2
// threads, Ipopt tol 1e-6, warm-started) from the recorded state at t = 7.9 s over the end of the
// move, 40 samples to t = 8.3 s, on the plant of paper_dms.toml (CVODE BDF 1e-10). Every sample
// succeeds, and each sample's plan matches the qLPV-NMPC's plan from the same state (both
// minimise the same cost, docs/dms_rover.md): the inputs over the horizon within 0.1 N m or N
// (the joint torques are about 200 N m; measured 0.046), the predicted positions within 3e-6 m
// or rad (measured 1.1e-6; the load tracking error is 2e-5 m). With the sensitivities out of
// CVODES' error test 21 of the 40 samples failed (Ipopt's Restoration_Failed on a continuity
// row, from t = 8.0 s).
TEST(RoverDms, ClosedLoopOverTheEndOfTheMoveSucceedsAndMatchesTheQlpvPlan) {
  constexpr double t0 = 7.9, dt = 0.01;
  constexpr int samples = 40;
  Vector x = recordedState(t0);
  ox::RoverDmsSettings s;
  s.mpc.shooting.threads = 2;
  ox::RoverDmsController dms("DMS-10", model(), s);
  ox::RoverQlpvMpcSettings q;
  q.problem.horizon = 10;
  ox::RoverQlpvMpcController qlpv("NMPC-10", model(), reference(), q);
  octane::solvers::CvodeSettings plant_settings;
  plant_settings.rtol = 1e-10;
  plant_settings.atol = 1e-10;
  ox::SimulatedPlant plant(model(), plant_settings);
  dms.reset(t0, x);
  qlpv.reset(t0, x);
  plant.reset(t0, x);
  Vector u(20), uq(20);
  octane::ControllerStats stats, qstats;
  double worst_input = 0.0, worst_position = 0.0;
  int failures = 0;
  for (int k = 0; k < samples; ++k) {
    const double t = t0 + k * dt;
    dms.computeInput(t, x, reference(), u, stats);
    if (stats.status != octane::SolveStatus::Success) {
      ++failures;
      ADD_FAILURE() << "sample at t = " << t << ": " << octane::toString(stats.status) << " "
                    << stats.detailText();
    }
    qlpv.computeInput(t, x, reference(), uq, qstats);
    ASSERT_EQ(qstats.status, octane::SolveStatus::Success) << "t = " << t;
    const auto& nlp = dms.mpc().nlp();
    const Matrix U = nlp.inputs(dms.lastResult().x);
    const Matrix Y = nlp.states(dms.lastResult().x);
    worst_input = std::max(worst_input, (U - qlpv.predictedInputs()).cwiseAbs().maxCoeff());
    worst_position = std::max(
        worst_position, (Y.topRows(20) - qlpv.predictedStates().topRows(20)).cwiseAbs().maxCoeff());
    plant.step(t, dt, x, u);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_LT(worst_input, 0.1);
  EXPECT_LT(worst_position, 3e-6);
  std::printf(
      "DMS-10 against NMPC-10 over t = 7.9..8.3 s: inputs within %.3g, positions within "
      "%.3g\n",
      worst_input, worst_position);
}
