// The generic reference types of experiment files (builtin/references.hpp): waypoints, csv,
// step, sinusoid and optimal on the double integrator, the cart-pole and the URDF arm; the csv
// file's errors by row and column; the inverse-dynamics feed-forward; the open-loop optimum; the
// controllers' preview of a moving reference; LQR about a moving reference; the shipped files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>

#include "config_files.hpp"
#include "octane/core/trajectory_reference.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/builtin/references.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/models/simple/double_integrator.hpp"
#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace octane::experiments {
namespace {

using test::replaced;
using test::TempDir;
using testing::messageOf;

std::string shippedConfig(const std::string& name) {
  std::ifstream in(std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments" / "configs" / name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An experiment of `model` (a [model] table's body) with `reference` as the [reference] body.
std::string experiment(const std::string& model, const std::string& reference,
                       const std::string& extra = "") {
  std::string s = "[experiment]\nname = \"ref\"\nduration = 2.0\ndt = 0.05\n" + extra;
  s += "\n[model]\n";
  s += model;
  s += "\n[reference]\n";
  s += reference;
  s += "\n[[controllers]]\ntype = \"qlpv_nmpc\"\nname = \"NMPC\"\nhorizon = 5\n";
  s += "[controllers.weights]\n";
  return s;
}
const std::string kDi = "type = \"double_integrator\"\nmass = 2.0\n";
const std::string kCp = "type = \"cart_pole\"\n";

std::string diWeights() { return "q = [1.0, 1.0]\nr = [1.0]\n"; }
std::string cpWeights() { return "q = [1.0, 1.0, 1.0, 1.0]\nr = [1.0]\n"; }

Experiment load(const TempDir& dir, const std::string& text, const std::string& name = "r.toml") {
  return loadExperiment(dir.write(name, text), builtinRegistry());
}

struct Ref {
  Vector x, u;
};
Ref eval(const Experiment& e, double t) {
  Ref r{Vector(e.reference->nx()), Vector(e.reference->nu())};
  e.reference->evaluate(t, r.x, r.u);
  return r;
}

TEST(WaypointsReference, LinearOnTheDoubleIntegratorWithInputs) {
  TempDir dir("ref_waypoints");
  const Experiment e = load(dir, experiment(kDi,
                                            "type = \"waypoints\"\ntimes = [0.0, 1.0, 3.0]\n"
                                            "x = [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]\n"
                                            "u = [[0.0], [1.0], [3.0]]\n") +
                                     diWeights());
  EXPECT_TRUE(eval(e, 0.5).x.isApprox((Vector(2) << 0.5, 0.0).finished()));
  EXPECT_TRUE(eval(e, 2.0).x.isApprox((Vector(2) << 1.0, 1.0).finished()));
  EXPECT_NEAR(eval(e, 2.0).u[0], 2.0, 1e-15);
  EXPECT_NEAR(eval(e, 10.0).x[1], 2.0, 0.0);  // held after the last time
  EXPECT_NEAR(eval(e, -1.0).x[0], 0.0, 0.0);
}

TEST(WaypointsReference, MinimumJerkWithDerivedVelocitiesAndInverseDynamics) {
  TempDir dir("ref_waypoints_mj");
  // Double integrator, mass 2: u_ref = 2 a_ref.
  const Experiment e =
      load(dir, experiment(kDi,
                           "type = \"waypoints\"\ninterpolation = \"minimum_jerk\"\n"
                           "velocities = \"derived\"\ninputs = \"inverse_dynamics\"\n"
                           "times = [0.0, 1.0]\nx = [[0.0], [1.0]]\n") +
                    diWeights());
  for (double t : {0.0, 0.25, 0.5, 1.0, 1.5}) {
    const double s = std::min(t, 1.0);
    const double p = s * s * s * (10 - 15 * s + 6 * s * s);
    const double v = t < 1.0 ? s * s * (30 - 60 * s + 30 * s * s) : 0.0;
    const double a = t < 1.0 ? s * (60 - 180 * s + 120 * s * s) : 0.0;
    const Ref r = eval(e, t);
    EXPECT_NEAR(r.x[0], p, 1e-12) << t;
    EXPECT_NEAR(r.x[1], v, 1e-12) << t;
    EXPECT_NEAR(r.u[0], 2.0 * a, 1e-9) << t;  // on the grid (every dt)
  }
  // Cart-pole: positions (cart, angle), velocities derived.
  const Experiment c =
      load(dir, experiment(kCp,
                           "type = \"waypoints\"\ninterpolation = \"cubic_hermite\"\n"
                           "velocities = \"derived\"\ntimes = [0.0, 1.0, 2.0]\n"
                           "x = [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]\n"
                           "slopes = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]]\n") +
                    cpWeights());
  EXPECT_NEAR(eval(c, 1.0).x[0], 1.0, 1e-15);
  EXPECT_NEAR(eval(c, 1.0).x[2], 0.5, 1e-15);  // the given slope is the velocity
  EXPECT_EQ(eval(c, 0.3).u[0], 0.0);           // inputs = "zero", the default
}

TEST(WaypointsReference, Errors) {
  TempDir dir("ref_waypoints_err");
  const auto msg = [&](const std::string& body) {
    return messageOf([&] { load(dir, experiment(kDi, body) + diWeights()); });
  };
  EXPECT_NE(msg("type = \"waypoints\"\ntimes = [0.0, 0.0]\nx = [[0.0, 0.0], [1.0, 0.0]]\n")
                .find("key 'reference.times': expected strictly increasing times"),
            std::string::npos);
  EXPECT_NE(msg("type = \"waypoints\"\ntimes = [0.0, 1.0]\nx = [[0.0, 0.0]]\n")
                .find("key 'reference.x': expected one state per time (2), got 1"),
            std::string::npos);
  EXPECT_NE(msg("type = \"waypoints\"\ntimes = [0.0, 1.0]\nx = [[0.0], [1.0]]\n")
                .find("key 'reference.x': entry 0: expected 2 numbers, got 1"),
            std::string::npos);
  EXPECT_NE(msg("type = \"waypoints\"\ntimes = [0.0, 1.0]\nx = [[0.0, 0.0], [1.0, 0.0]]\n"
                "u = [[0.0], [1.0]]\ninputs = \"inverse_dynamics\"\n")
                .find("key 'reference.inputs': expected no inputs = \"inverse_dynamics\""),
            std::string::npos);
  EXPECT_NE(msg("type = \"waypoints\"\ntimes = [0.0, 1.0]\nx = [[0.0, 0.0], [1.0, 0.0]]\n"
                "slopes = [[0.0, 0.0], [1.0, 0.0]]\n")
                .find("key 'reference.slopes': slopes are for interpolation = \"cubic_hermite\""),
            std::string::npos);
  EXPECT_NE(msg("type = \"waypoints\"\ntimes = [0.0, 1.0]\nx = [[0.0, 0.0], [1.0, 0.0]]\n"
                "typo = 1\n")
                .find("unknown key 'reference.typo'"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------

std::string csvExperiment(const std::string& file = "ref.csv", const std::string& more = "") {
  return experiment(kCp, "type = \"csv\"\nfile = \"" + file + "\"\n" + more) + cpWeights();
}
const std::string kHeader = "t,cart position,pole angle,cart velocity,pole angular velocity\n";

TEST(CsvReference, ReadsColumnsByNameAndInterpolates) {
  TempDir dir("ref_csv");
  // Columns in any order; the input column is the feed-forward.
  dir.write("ref.csv",
            "t,pole angle,cart force,cart position,cart velocity,pole angular velocity\n"
            "0,0,0,0,0,0\n1,0,2,1,1,0\n2,0.5,4,1,0,0\n");
  const Experiment e = load(dir, csvExperiment());
  EXPECT_TRUE(eval(e, 0.5).x.isApprox((Vector(4) << 0.5, 0.0, 0.5, 0.0).finished()));
  EXPECT_NEAR(eval(e, 1.5).u[0], 3.0, 1e-15);
  EXPECT_NEAR(eval(e, 1.5).x[1], 0.25, 1e-15);
  EXPECT_NEAR(eval(e, 5.0).x[1], 0.5, 0.0);  // the last row held
  // A sub-folder, relative to the experiment file.
  std::filesystem::create_directories(dir.path() / "data");
  dir.write("data/other.csv", kHeader + "0,0,0,0,0\n1,1,0,0,0\n");
  const Experiment f =
      load(dir, csvExperiment("data/other.csv", "interpolation = \"cubic_hermite\"\n"));
  EXPECT_NEAR(eval(f, 0.5).x[0], 0.5, 1e-15);  // ends at rest: the smoothstep's midpoint
  EXPECT_EQ(eval(f, 0.5).u[0], 0.0);           // no input column: zero
  // The double integrator (mass 2), its force by inverse dynamics: 2 (dv/dt) = 2 on [0, 1].
  dir.write("di.csv", "t,position,velocity\n0,0,0\n1,0.5,1\n2,1.5,1\n");
  const Experiment d = load(dir, experiment(kDi,
                                            "type = \"csv\"\nfile = \"di.csv\"\n"
                                            "inputs = \"inverse_dynamics\"\n") +
                                     diWeights());
  EXPECT_NEAR(eval(d, 0.5).x[0], 0.25, 1e-15);
  EXPECT_NEAR(eval(d, 0.5).u[0], 2.0, 1e-9);
  EXPECT_NEAR(eval(d, 1.5).u[0], 0.0, 1e-9);
}

TEST(CsvReference, ErrorsNameTheFileRowAndColumn) {
  TempDir dir("ref_csv_err");
  const auto msg = [&](const std::string& csv, const std::string& more = "") {
    dir.write("bad.csv", csv);
    return messageOf([&] { load(dir, csvExperiment("bad.csv", more)); });
  };
  const auto has = [](const std::string& m, const std::string& part) {
    EXPECT_NE(m.find(part), std::string::npos) << m << "\n  expected: " << part;
  };
  has(msg(kHeader + "0,0,0,0,0\n0.5,abc,0,0,0\n"),
      "key 'reference.file': bad.csv: row 3, column 'cart position': expected a number, got 'abc'");
  has(msg(kHeader + "0,0,0,0,0\n0.5,nan,0,0,0\n"),
      "bad.csv: row 3, column 'cart position': expected a finite number, got nan");
  has(msg(kHeader + "0,0,0,0,0\n1,0,0,0,0\n1,0,0,0,0\n"),
      "bad.csv: row 4, column 't': expected strictly increasing times, got 1 after 1");
  has(msg(kHeader + "0,0,0,0\n"), "bad.csv: row 2: expected 5 fields, got 4");
  has(msg(kHeader + "0,0,,0,0\n"),
      "bad.csv: row 2, column 'pole angle': expected a number, got ''");
  has(msg("t,cart position,pole angle,cart velocity\n0,0,0,0\n"),
      "bad.csv: row 1: missing state column(s) pole angular velocity");
  has(msg("t,cart position,pole angle,cart velocity,pole angular velocity,speed\n0,0,0,0,0,0\n"),
      "bad.csv: row 1, column 6: unknown column 'speed' (expected t, then the model's state and "
      "input names: t, cart position");
  has(msg("cart position,t,pole angle,cart velocity,pole angular velocity\n0,0,0,0,0\n"),
      "bad.csv: row 1: expected the first column to be 't'");
  has(msg(kHeader), "bad.csv: no data rows after the header");
  has(msg(""), "bad.csv: empty file");
  has(msg(kHeader + "0,0,0,0,0\n", "inputs = \"sometimes\"\n"), "key 'reference.inputs'");
  has(messageOf([&] { load(dir, csvExperiment("missing.csv")); }),
      "key 'reference.file': cannot read");
  // Limits: 4 MiB, 100000 rows, checked before parsing.
  has(msg(kHeader + std::string(kMaxReferenceFileSize, '0')),
      "bytes, more than the 4194304 bytes a reference file may have");
  std::string many = kHeader;
  for (int k = 0; k <= kMaxReferenceRows + 1; ++k) many += "\n";
  has(msg(many), "more than 100000 rows (the limit of reference files)");
  has(msg(kHeader + std::string(100, ',') + "\n"), "more fields than rows of t, 4 states");
}

// ---------------------------------------------------------------------------------------------

TEST(StepAndSinusoidReferences, ValuesOnTwoModels) {
  TempDir dir("ref_step");
  const Experiment s = load(dir, experiment(kCp,
                                            "type = \"step\"\nx0 = [0.0, 0.0, 0.0, 0.0]\n"
                                            "x1 = [1.0, 0.0, 0.0, 0.0]\ntime = [0.5, 1, 1, 1]\n") +
                                     cpWeights());
  EXPECT_EQ(eval(s, 0.49).x[0], 0.0);
  EXPECT_EQ(eval(s, 0.5).x[0], 1.0);
  const Experiment d = load(dir, experiment(kDi,
                                            "type = \"step\"\nvelocities = \"derived\"\n"
                                            "x1 = [2.0]\ntime = 1.0\nu = [0.5]\n") +
                                     diWeights());
  EXPECT_EQ(eval(d, 0.99).x[0], 0.0);
  EXPECT_EQ(eval(d, 1.0).x[0], 2.0);
  EXPECT_EQ(eval(d, 1.0).x[1], 0.0);
  EXPECT_EQ(eval(d, 1.0).u[0], 0.5);

  // Sinusoid on the double integrator with a consistent velocity and its inverse dynamics
  // (mass 2: u = -2 A w^2 sin(w t)).
  const double w = 2 * std::numbers::pi * 0.5;
  const std::string sine =
      "type = \"sinusoid\"\nvelocities = \"derived\"\n"
      "offset = 1.0\namplitude = 0.5\nfrequency = 0.5\nphase = 0.0\n"
      "inputs = \"inverse_dynamics\"\n";
  const Experiment e = load(dir, experiment(kDi, sine) + diWeights());
  for (double t : {0.0, 0.3, 1.1}) {
    const Ref r = eval(e, t);
    EXPECT_NEAR(r.x[0], 1.0 + 0.5 * std::sin(w * t), 1e-14);
    EXPECT_NEAR(r.x[1], 0.5 * w * std::cos(w * t), 1e-14);
    EXPECT_NEAR(r.u[0], -2.0 * 0.5 * w * w * std::sin(w * t), 1e-6) << t;
  }
  // Per-state sinusoid on the cart-pole, velocities as given.
  const Experiment c = load(dir, experiment(kCp,
                                            "type = \"sinusoid\"\nfrequency = [1.0, 0, 0, 0]\n"
                                            "amplitude = [0.0, 0, 0, 0]\n") +
                                     cpWeights());
  EXPECT_EQ(eval(c, 0.7).x.norm(), 0.0);
  EXPECT_NE(messageOf([&] {
              load(dir, experiment(kCp, "type = \"sinusoid\"\namplitude = 1.0\n") + cpWeights());
            }).find("key 'reference.frequency': missing"),
            std::string::npos);
  EXPECT_NE(messageOf([&] {
              load(dir, experiment(kCp, "type = \"step\"\nx1 = [1.0, 0, 0, 0]\ntime = [1, 2]\n") +
                            cpWeights());
            }).find("key 'reference.time': expected an array of 4 numbers, got 2"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------

TEST(OptimalReference, BeatsASimpleFeasibleGuessAndEndsAtTheGoal) {
  // The double integrator from x = (1, 0) to rest at 0 in 4 s: the open-loop optimum's cost is
  // not above that of the PD law u = -(x + 2 v) simulated with the same held inputs (a simple
  // feasible guess), and its end point is near the goal.
  const models::DoubleIntegrator model(1.0);
  OpenLoopSettings s;
  s.x_start = (Vector(2) << 1.0, 0.0).finished();
  s.x_goal = Vector::Zero(2);
  s.u_goal = Vector::Zero(1);
  s.q = (Vector(2) << 1.0, 0.1).finished();
  s.r = Vector::Constant(1, 0.1);
  s.q_terminal = (Vector(2) << 100.0, 100.0).finished();
  s.duration = 4.0;
  s.intervals = 80;
  const OpenLoopOptimum o = solveOpenLoopOptimum(model, s);
  ASSERT_TRUE(o.success) << o.solver_status;
  const double h = o.dt;
  double guess = 0.0;
  Vector x = s.x_start;
  for (int k = 0; k < s.intervals; ++k) {
    const double u = -(x[0] + 2.0 * x[1]);
    guess += 0.5 * (s.q[0] * x[0] * x[0] + s.q[1] * x[1] * x[1] + s.r[0] * u * u);
    x = (Vector(2) << x[0] + h * x[1] + 0.5 * h * h * u, x[1] + h * u).finished();
  }
  guess += 0.5 * (s.q_terminal[0] * x[0] * x[0] + s.q_terminal[1] * x[1] * x[1]);
  EXPECT_LE(o.objective, guess);
  EXPECT_LT(o.X.col(s.intervals).norm(), 0.02);
  EXPECT_NEAR((o.X.col(0) - s.x_start).norm(), 0.0, 1e-9);
}

TEST(OptimalReference, TrackedOnTwoModels) {
  TempDir dir("ref_optimal");
  // The cart-pole from 0.5 m off and tilted to upright in 3 s under a 5 N limit; the reference is
  // the plan, which an NMPC tracks.
  const std::string cp =
      "[experiment]\nname = \"o\"\nduration = 3.0\ndt = 0.05\nx0 = [0.5, 0.2, 0.0, 0.0]\n"
      "[model]\ntype = \"cart_pole\"\ninput_lower = [-5.0]\ninput_upper = [5.0]\n"
      "[reference]\ntype = \"optimal\"\nq = [10.0, 10.0, 1.0, 1.0]\nr = [0.1]\n"
      "q_terminal = [100.0, 100.0, 10.0, 10.0]\n"
      "[[controllers]]\ntype = \"qlpv_nmpc\"\nname = \"N\"\nhorizon = 10\n"
      "[controllers.weights]\nq = [10.0, 10.0, 1.0, 1.0]\nr = [0.1]\n";
  Experiment e = load(dir, cp);
  const Ref end = eval(e, 3.0);
  EXPECT_LT(end.x.norm(), 0.05);
  EXPECT_NEAR((eval(e, 0.0).x - e.settings.x0).norm(), 0.0, 1e-9);
  double peak = 0.0;
  for (double t = 0.0; t < 3.0; t += 0.01) peak = std::max(peak, std::abs(eval(e, t).u[0]));
  EXPECT_LE(peak, 5.0 + 1e-6);
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  double e_rms = 0.0;
  for (const auto& v : out.metrics[0].named()) {
    if (v.key == "e_norm_rms") e_rms = v.value;
  }
  EXPECT_LT(e_rms, 0.01);  // the NMPC follows the plan it was given

  // The double integrator, with x_start in the table (no [experiment] x0), goal (1, 0).
  const Experiment d = load(
      dir, experiment(kDi,
                      "type = \"optimal\"\nx_start = [0.0, 0.0]\nx = [1.0, 0.0]\n"
                      "q = [1.0, 1.0]\nr = [0.01]\nq_terminal = [100.0, 100.0]\nintervals = 20\n") +
               diWeights());
  EXPECT_NEAR(eval(d, 2.0).x[0], 1.0, 0.05);
  EXPECT_EQ(d.settings.x0, Vector::Zero(2));
  // Without a start: an error naming x_start.
  const std::string m = messageOf([&] {
    load(dir, experiment(kDi, "type = \"optimal\"\nq = [1.0, 1.0]\nr = [0.01]\n") + diWeights());
  });
  EXPECT_NE(m.find("key 'reference.x_start': missing"), std::string::npos) << m;
  // Too many intervals.
  const std::string n = messageOf([&] {
    load(dir, experiment(kDi,
                         "type = \"optimal\"\nx_start = [0.0, 0.0]\nq = [1.0, 1.0]\nr = [0.01]\n"
                         "intervals = 2001\n") +
                  diWeights());
  });
  EXPECT_NE(n.find("key 'reference.intervals'"), std::string::npos) << n;
  // A failed solve says Ipopt's status.
  const std::string f = messageOf([&] {
    load(dir, experiment(kCp,
                         "type = \"optimal\"\nx_start = [0.0, 0.3, 0.0, 0.0]\n"
                         "x = [1.0, 0.0, 0.0, 0.0]\nq = [1.0, 1.0, 1.0, 1.0]\nr = [0.01]\n"
                         "max_iterations = 1\n") +
                  cpWeights());
  });
  EXPECT_NE(f.find("the open-loop optimum (direct multiple shooting, Ipopt) was not found: "
                   "Ipopt returned Maximum_Iterations_Exceeded"),
            std::string::npos)
      << f;
}

std::string withLqr(const std::string& model, const std::string& reference,
                    const std::string& weights) {
  return "[experiment]\nname = \"lqr\"\nduration = 4.0\ndt = 0.05\n[model]\n" + model +
         "[reference]\n" + reference +
         "[[controllers]]\ntype = \"lqr\"\nname = \"LQR\"\n[controllers.weights]\n" + weights;
}

TEST(LqrOnAMovingReference, WorksFromAnEquilibriumAndSaysWhenTheStartIsNone) {
  TempDir dir("ref_lqr");
  // Minimum-jerk waypoints start at rest: LQR about the first point tracks the motion.
  const std::string moving =
      "type = \"waypoints\"\ninterpolation = \"minimum_jerk\"\n"
      "velocities = \"derived\"\ntimes = [0.0, 1.0, 2.0]\n";
  for (const auto& [model, reference, weights] :
       {std::tuple{kDi, moving + "x = [[0.0], [1.0], [0.0]]\ninputs = \"inverse_dynamics\"\n",
                   diWeights()},
        std::tuple{kCp, moving + "x = [[0.0, 0.0], [0.3, 0.0], [0.0, 0.0]]\n",
                   std::string("q = [10.0, 10.0, 1.0, 1.0]\nr = [0.1]\n")}}) {
    Experiment e = load(dir, withLqr(model, reference, weights));
    const ExperimentOutput out = runExperiment(e, dir.path() / "results");
    double rms = 0.0, final_error = 1.0, failures = 1.0;
    for (const auto& v : out.metrics[0].named()) {
      if (v.key == "e_norm_rms") rms = v.value;
      if (v.key == "e_norm_final") final_error = v.value;
      if (v.key == "failures") failures = v.value;
    }
    // It follows (no preview: the cart-pole's pole leans behind the motion) and settles.
    EXPECT_LT(rms, 1.0) << model;
    EXPECT_LT(final_error, 0.05) << model;
    EXPECT_EQ(failures, 0.0) << model;
  }
  // A sinusoid with consistent velocity moves at t = 0: no equilibrium, and LQR says so.
  const std::string sine =
      "type = \"sinusoid\"\nvelocities = \"derived\"\namplitude = 0.5\n"
      "frequency = 0.5\ninputs = \"inverse_dynamics\"\n";
  const std::string m = messageOf([&] { load(dir, withLqr(kDi, sine, diWeights())); });
  EXPECT_NE(m.find("controllers[0] ('LQR'): LQR 'LQR': the operating point (x_op, u_op) is not "
                   "an equilibrium of model 'double integrator'"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("the LQR is linearised about the reference at t = 0"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------------
// Preview: the controllers see the reference over their horizon.

/// The reference frozen at one time.
class FrozenReference final : public ReferenceTrajectory {
 public:
  FrozenReference(const ReferenceTrajectory& inner, double t) : inner_(inner), t_(t) {}
  int nx() const override { return inner_.nx(); }
  int nu() const override { return inner_.nu(); }
  void evaluate(double, VectorRef x, VectorRef u) const override { inner_.evaluate(t_, x, u); }

 private:
  const ReferenceTrajectory& inner_;
  double t_;
};

/// A controller that sees the reference held at the current sample (`at_start`: at t = 0) over
/// its whole horizon, instead of the future reference.
class HeldReferenceController final : public Controller {
 public:
  HeldReferenceController(std::unique_ptr<Controller> inner, bool at_start)
      : Controller(inner->name(), inner->nx(), inner->nu()),
        inner_(std::move(inner)),
        at_start_(at_start) {}

 protected:
  void doReset(double t0, const VectorCRef& x0) override { inner_->reset(t0, x0); }
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override {
    const FrozenReference held(reference, at_start_ ? 0.0 : t);
    inner_->computeInput(t, x, held, u, stats);
  }

 private:
  std::unique_ptr<Controller> inner_;
  bool at_start_;
};

ExperimentRegistry previewRegistry() {
  ExperimentRegistry r = builtinRegistry();
  for (const std::string base : {"qlpv_nmpc", "dms"}) {
    for (const bool at_start : {false, true}) {
      const ControllerFactory make = *builtinRegistry().controller(base);
      r.addController(base + (at_start ? "_held_first" : "_held"),
                      [make, at_start](ConfigNode& t, const ControllerContext& c) {
                        return std::make_unique<HeldReferenceController>(make(t, c), at_start);
                      });
    }
  }
  return r;
}

/// RMS error of `key` per controller.
std::map<std::string, double> errorRms(const TempDir& dir, const std::string& text,
                                       const std::string& key) {
  Experiment e = loadExperiment(dir.write("preview.toml", text), previewRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  std::map<std::string, double> m;
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) {
      if (v.key == key) m[r.name] = v.value;
    }
  }
  for (const auto& [name, value] : m)
    std::cout << "  " << name << ": " << key << " " << value << "\n";
  return m;
}

std::string previewControllers(const std::string& type, const std::string& weights) {
  std::string s;
  for (const std::string suffix : {"", "_held", "_held_first"}) {
    s += "[[controllers]]\ntype = \"" + type + suffix + "\"\nname = \"" + type + suffix +
         "\"\nhorizon = 20\n[controllers.weights]\n" + weights;
  }
  return s;
}

TEST(ReferencePreview, MpcsTrackARampWithLessLagThanWithTheReferenceHeld) {
  TempDir dir("ref_preview_di");
  // Double integrator: a ramp of 1 m/s from t = 0.5 s to 2.5 s (linear waypoints, velocity
  // derived); the position error is the lag.
  const std::string text = "[experiment]\nname = \"ramp\"\nduration = 3.0\ndt = 0.05\n[model]\n" +
                           kDi +
                           "[reference]\ntype = \"waypoints\"\nvelocities = \"derived\"\n"
                           "times = [0.0, 0.5, 2.5]\nx = [[0.0], [0.0], [2.0]]\n" +
                           previewControllers("qlpv_nmpc", "q = [10.0, 1.0]\nr = [0.01]\n") +
                           previewControllers("dms", "q = [10.0, 1.0]\nr = [0.01]\n");
  const auto m = errorRms(dir, text, "e_rms.position");
  for (const std::string type : {"qlpv_nmpc", "dms"}) {
    EXPECT_LT(m.at(type), 0.5 * m.at(type + "_held")) << type;
    EXPECT_LT(m.at(type + "_held"), m.at(type + "_held_first")) << type;
  }
  // The two NMPCs solve the same problem.
  EXPECT_NEAR(m.at("qlpv_nmpc"), m.at("dms"), 1e-4 * m.at("dms"));
}

TEST(ReferencePreview, CartPoleTracksWaypointsBetterThanTheirFirstPointHeld) {
  TempDir dir("ref_preview_cp");
  // The cart moves 0.5 m and back by minimum-jerk waypoints with the pole upright. Held at the
  // current sample the NMPC chases the cart's motion (worse than not moving at all); with the
  // preview it tracks best.
  const std::string text =
      "[experiment]\nname = \"wp\"\nduration = 3.0\ndt = 0.05\n[model]\n" + kCp +
      "[reference]\ntype = \"waypoints\"\ninterpolation = \"minimum_jerk\"\n"
      "velocities = \"derived\"\ntimes = [0.0, 1.0, 2.0]\n"
      "x = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]]\n" +
      previewControllers("qlpv_nmpc", "q = [10.0, 10.0, 1.0, 1.0]\nr = [0.1]\n");
  for (const std::string key : {"e_norm_rms", "e_rms.cart position"}) {
    const auto m = errorRms(dir, text, key);
    EXPECT_LT(m.at("qlpv_nmpc"), 0.8 * m.at("qlpv_nmpc_held")) << key;
    EXPECT_LT(m.at("qlpv_nmpc"), 0.8 * m.at("qlpv_nmpc_held_first")) << key;
  }
}

// ---------------------------------------------------------------------------------------------

TEST(ReferenceFactories, EvaluateDoesNotAllocate) {
  ASSERT_TRUE(testing::allocationCountingWorks());
  TempDir dir("ref_alloc");
  dir.write("ref.csv", kHeader + "0,0,0,0,0\n1,1,0,0,0\n2,0,0,0,0\n");
  std::vector<Experiment> experiments;
  experiments.push_back(load(dir, csvExperiment("ref.csv", "inputs = \"inverse_dynamics\"\n")));
  experiments.push_back(
      load(dir, experiment(kCp,
                           "type = \"waypoints\"\ninterpolation = \"minimum_jerk\"\n"
                           "velocities = \"derived\"\ntimes = [0.0, 1.0]\n"
                           "x = [[0.0, 0.0], [1.0, 0.0]]\nu = [[0.0], [1.0]]\n") +
                    cpWeights()));
  experiments.push_back(load(dir, experiment(kDi,
                                             "type = \"optimal\"\nx_start = [1.0, 0.0]\n"
                                             "q = [1.0, 1.0]\nr = [0.1]\nintervals = 10\n") +
                                      diWeights()));
  Vector x(4), u(1);
  testing::AllocationCounter count;
  for (const auto& e : experiments) {
    for (double t = -0.1; t < 3.0; t += 0.01)
      e.reference->evaluate(t, x.head(e.reference->nx()), u);
  }
  EXPECT_EQ(count.allocations(), 0);
}

TEST(ReferenceFactories, ArmInverseDynamicsAtRestIsItsGravityTorque) {
  // The goal of arm_point_to_point.toml is held by these torques (its [reference] u); the
  // waypoints' feed-forward after the last waypoint must be the same.
  TempDir dir("ref_arm");
  std::string text = shippedConfig("arm_waypoints.toml");
  const Experiment e = load(dir, text, "arm_waypoints.toml");
  const Ref r = eval(e, 3.5);
  Vector gravity(7);
  gravity << 0.0, -52.545473679124, -133.112501691250, -46.479273212566, -5.681851294462,
      3.315002089401, 0.0;
  EXPECT_LT((r.u - gravity).norm(), 1e-6) << r.u.transpose();
  EXPECT_EQ(r.x.tail(7).norm(), 0.0);
  // x0 is the reference at t = 0, an equilibrium: the LQR was built.
  EXPECT_EQ(e.controllers.size(), 4u);
}

std::map<std::string, std::map<std::string, double>> runShipped(const std::string& name,
                                                                const std::string& text) {
  TempDir dir("ref_shipped");
  // The shipped file with its data/ folder beside it, as in experiments/configs.
  const std::filesystem::path configs =
      std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments" / "configs";
  std::filesystem::copy(configs / "data", dir.path() / "data");
  Experiment e = loadExperiment(dir.write(name, text), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  std::map<std::string, std::map<std::string, double>> m;
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) m[r.name][v.key] = v.value;
  }
  return m;
}

TEST(ShippedReferences, CartPoleTrackingFollowsTheCartMotion) {
  const auto m = runShipped("cartpole_tracking.toml", shippedConfig("cartpole_tracking.toml"));
  ASSERT_EQ(m.size(), 4u);
  for (const auto& [name, r] : m) {
    EXPECT_EQ(r.at("failures"), 0.0) << name;
    EXPECT_LT(r.at("e_norm_rms"), 0.5) << name;
    EXPECT_LT(r.at("e_peak.pole angle"), 0.1) << name;
  }
  // The NMPCs preview the motion and track it better than LQR.
  for (const char* name : {"qLPV-NMPC", "qLPV-NMPC-RTI", "DMS-Ipopt"}) {
    EXPECT_LT(m.at(name).at("e_norm_rms"), 0.5 * m.at("LQR").at("e_norm_rms")) << name;
  }
}

TEST(ShippedReferences, ArmFollowsItsWaypoints) {
  const auto m = runShipped("arm_waypoints.toml", shippedConfig("arm_waypoints.toml"));
  ASSERT_EQ(m.size(), 4u);
  for (const auto& [name, r] : m) {
    EXPECT_EQ(r.at("failures"), 0.0) << name;
    EXPECT_LT(r.at("e_norm_rms"), 0.05) << name;
    EXPECT_LT(r.at("e_norm_final"), 0.02) << name;
  }
}

}  // namespace
}  // namespace octane::experiments
