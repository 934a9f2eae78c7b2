// The generic controller types of experiment files (lqr, qlpv_nmpc, dms) on models that know
// nothing of them, with actuator limits declared in [model]: the shipped cart-pole comparison and
// swing-up files, what the limits reach (plant, controllers, metrics) and the errors.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "config_files.hpp"
#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/formulations/lqr/lqr_controller.hpp"
#include "octane/testing/error_message.hpp"

namespace octane::experiments {
namespace {

using test::replaced;
using test::TempDir;

std::string shippedConfig(const std::string& name) {
  std::ifstream in(std::filesystem::path(OCTANE_SOURCE_DIR) / "experiments" / "configs" / name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using Metrics = std::map<std::string, std::map<std::string, double>>;

Metrics runText(const TempDir& dir, const std::string& file, const std::string& text) {
  Experiment e = loadExperiment(dir.write(file, text), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  Metrics m;
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) m[r.name][v.key] = v.value;
  }
  return m;
}

TEST(GenericTypes, CartPoleComparisonRunsEveryFormulationInOneTable) {
  TempDir dir("generic_compare");
  // The shipped file over its first second (the limit binds at the start).
  const std::string text =
      replaced(shippedConfig("cartpole_compare.toml"), "duration = 5.0", "duration = 1.0");
  const Metrics m = runText(dir, "cartpole_compare.toml", text);
  ASSERT_EQ(m.size(), 6u);
  for (const auto& [name, r] : m) {
    EXPECT_EQ(r.at("failures"), 0.0) << name;
    EXPECT_EQ(r.at("bound_violations"), 0.0) << name;
    EXPECT_NEAR(r.at("u_peak.cart force"), 5.0, 1e-6) << name;  // the limit binds for all
  }
  // The NMPCs solve the same problem: they agree with each other (RTI and NLopt to their
  // tolerance), and differ from the clipped LQR.
  const double reference = m.at("DMS-Ipopt-RK4").at("e_norm_rms");
  for (const char* name : {"qLPV-NMPC", "qLPV-NMPC-RTI", "DMS-Ipopt-CVODES", "DMS-NLopt"}) {
    EXPECT_NEAR(m.at(name).at("e_norm_rms"), reference, 1e-3 * reference) << name;
  }
  EXPECT_NEAR(m.at("qLPV-NMPC").at("e_norm_rms"), reference, 1e-6 * reference);
  EXPECT_GT(std::abs(m.at("LQR").at("e_norm_rms") - reference), 1e-4 * reference);
}

TEST(GenericTypes, SwingUpFailsForLqrAndSucceedsForTheNmpcs) {
  TempDir dir("generic_swingup");
  const Metrics m = runText(dir, "cartpole_swingup.toml", shippedConfig("cartpole_swingup.toml"));
  ASSERT_EQ(m.size(), 3u);
  EXPECT_GT(std::abs(m.at("LQR").at("e_final.pole angle")), 1.0);
  for (const char* name : {"qLPV-NMPC", "DMS-Ipopt"}) {
    EXPECT_LT(std::abs(m.at(name).at("e_final.pole angle")), 0.05) << name;
    EXPECT_LT(m.at(name).at("e_norm_final"), 0.1) << name;
    EXPECT_EQ(m.at(name).at("failures"), 0.0) << name;
    EXPECT_LE(m.at(name).at("u_peak.cart force"), 15.0 + 1e-9) << name;
  }
}

constexpr const char* kLimited = R"(
[experiment]
name = "limited"
duration = 0.2
dt = 0.05
x0 = [1.0, 0.0]

[model]
type = "double_integrator"
input_lower = [-0.5]
input_upper = [inf]

[plant]
saturate_inputs = true

[[controllers]]
type = "lqr"
name = "LQR"
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]

[[controllers]]
type = "qlpv_nmpc"
name = "NMPC"
horizon = 10
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]
)";

TEST(GenericTypes, ModelLimitsReachPlantControllersAndMetrics) {
  TempDir dir("generic_limits");
  Experiment e = loadExperiment(dir.write("limited.toml", kLimited), builtinRegistry());
  ASSERT_EQ(e.model.input_lower.size(), 1);
  EXPECT_EQ(e.model.input_lower(0), -0.5);
  EXPECT_EQ(e.model.input_upper(0), INFINITY);
  ASSERT_TRUE(e.metrics.input_lower.has_value());  // the metrics' default bounds
  EXPECT_EQ((*e.metrics.input_lower)(0), -0.5);
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  for (const auto& record : out.records) {
    // Both push back from x = 1 as hard as the limit allows, never beyond.
    EXPECT_NEAR(record.u(0, 0), -0.5, 1e-6) << record.controller;
    EXPECT_GE(record.u.minCoeff(), -0.5 - 1e-6) << record.controller;
  }
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) {
      if (v.key == "bound_violations") {
        EXPECT_EQ(v.value, 0.0) << r.name;
      }
    }
  }
}

// One LQR, one meaning: built in C++ on a problem with the actuator limits as input bounds, it
// clips like the file's `lqr` type (LqrSettings::saturate), run for run, with the plant not
// saturating (so a violation would be counted).
TEST(GenericTypes, AnLqrBuiltInCppSaturatesLikeTheFilesLqr) {
  TempDir dir("generic_lqr_cpp");
  std::string text = replaced(kLimited, "saturate_inputs = true", "saturate_inputs = false");
  text = replaced(text, "duration = 0.2", "duration = 1.0");
  Experiment e = loadExperiment(dir.write("limited.toml", text), builtinRegistry());
  e.controllers.resize(1);  // the file's LQR only
  OptimalControlProblem problem(*e.model.model, 100, e.settings.dt);
  problem.addStageCost(std::make_unique<QuadraticStateCost>(
      "state", Matrix(Eigen::Vector2d(10.0, 1.0).asDiagonal()), 1));
  problem.addStageCost(
      std::make_unique<QuadraticInputCost>("input", 2, Matrix::Constant(1, 1, 0.01)));
  problem.addStageConstraint(
      std::make_unique<InputBounds>("force", 2, e.model.input_lower, e.model.input_upper));
  e.controllers.push_back(std::make_unique<formulations::LqrController>(
      problem, Vector::Zero(2), Vector::Zero(1), formulations::LqrSettings{}, "LQR-C++"));
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  ASSERT_EQ(out.records.size(), 2u);
  EXPECT_GT(out.records[0].u.rows() * out.records[0].u.cols(), 0);
  EXPECT_EQ(out.records[0].u, out.records[1].u);
  EXPECT_NEAR(out.records[1].u.minCoeff(), -0.5, 1e-12);  // the limit binds
  for (const auto& r : out.metrics) {
    for (const auto& v : r.named()) {
      if (v.key == "bound_violations") {
        EXPECT_EQ(v.value, 0.0) << r.name;
      }
    }
  }
}

TEST(GenericTypes, TheAppliedInputIsRecordedBesideTheCommandedOne) {
  TempDir dir("generic_applied");
  // An LQR that does not clip commands far beyond the limit; the plant saturates.
  Experiment e = loadExperiment(
      dir.write("applied.toml",
                replaced(kLimited, "name = \"LQR\"", "name = \"LQR\"\nclip_to_limits = false")),
      builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  const RunRecord& lqr = out.records.front();
  ASSERT_EQ(lqr.u_applied.cols(), lqr.u.cols());
  EXPECT_LT(lqr.u(0, 0), -1.0);                 // commanded
  EXPECT_DOUBLE_EQ(lqr.u_applied(0, 0), -0.5);  // applied
  for (Eigen::Index k = 0; k < lqr.u.cols(); ++k) {
    EXPECT_DOUBLE_EQ(lqr.u_applied(0, k), std::max(lqr.u(0, k), -0.5)) << k;
  }
  // experiment.json tells a plot script which folders are this experiment's runs and the limits.
  const auto summary = nlohmann::json::parse(test::readFile(out.directory / "experiment.json"));
  EXPECT_EQ(summary["runs"][0]["folder"], "LQR");
  EXPECT_EQ(summary["model"]["input_names"][0], "force");
  EXPECT_EQ(summary["model"]["input_lower"][0], -0.5);
  EXPECT_TRUE(summary["model"]["input_upper"][0].is_null());  // +inf
  const std::string csv = test::readFile(out.directory / "LQR" / "trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,position,velocity,position_ref,velocity_ref,force,force_ref,force_applied,status,"
            "iterations,residual,detail");
}

// qp_solver selects the qLPV-NMPC's QP backend from the file: the sparse KKT interior point
// (SuiteSparse) gives the Riccati one's closed loop, and an unknown backend is named.
TEST(GenericTypes, TheQlpvNmpcsQpBackendIsSelectable) {
  TempDir dir("generic_qp_solver");
  const std::string two = kLimited + std::string(R"(
[[controllers]]
type = "qlpv_nmpc"
name = "NMPC sparse"
horizon = 10
qp_solver = "sparse_kkt"
[controllers.weights]
q = [10.0, 1.0]
r = [0.01]
)");
  Experiment e = loadExperiment(dir.write("backends.toml", two), builtinRegistry());
  const ExperimentOutput out = runExperiment(e, dir.path() / "results");
  ASSERT_EQ(out.records.size(), 3u);
  const RunRecord& riccati = out.records[1];
  const RunRecord& sparse = out.records[2];
  ASSERT_EQ(sparse.controller, "NMPC sparse");
  EXPECT_LT((riccati.u - sparse.u).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((riccati.x - sparse.x).cwiseAbs().maxCoeff(), 1e-5);
  const std::string message = testing::messageOf([&] {
    loadExperiment(dir.write("bad.toml", replaced(two, "\"sparse_kkt\"", "\"hpipm\"")),
                   builtinRegistry());
  });
  EXPECT_NE(message.find("controllers[2].qp_solver"), std::string::npos) << message;
  EXPECT_NE(message.find("riccati, sparse_kkt"), std::string::npos) << message;
}

TEST(GenericTypes, BadLimitsAndKeysAreNamed) {
  TempDir dir("generic_errors");
  auto error = [&](const std::string& text) {
    return testing::messageOf(
        [&] { loadExperiment(dir.write("bad.toml", text), builtinRegistry()); });
  };
  EXPECT_NE(error(replaced(kLimited, "input_upper = [inf]", "input_upper = [-1.0]"))
                .find("key 'model.input_upper': expected input_lower <= input_upper"),
            std::string::npos);
  EXPECT_NE(error(replaced(kLimited, "input_lower = [-0.5]", "input_lower = [-0.5, 1.0]"))
                .find("key 'model.input_lower': expected an array of 1 numbers, got 2"),
            std::string::npos);
  EXPECT_NE(error(replaced(kLimited, "input_lower = [-0.5]", "input_lower = [nan]"))
                .find("model.input_lower"),
            std::string::npos);
  // Without limits a clipped LQR is a contradiction.
  std::string no_limits = replaced(kLimited, "input_lower = [-0.5]\ninput_upper = [inf]\n", "");
  no_limits = replaced(no_limits, "saturate_inputs = true", "saturate_inputs = false");
  EXPECT_NE(error(replaced(no_limits, "name = \"LQR\"", "name = \"LQR\"\nclip_to_limits = true"))
                .find("clip_to_limits"),
            std::string::npos);
  EXPECT_NE(error(replaced(kLimited, "type = \"qlpv_nmpc\"", "type = \"dms\"\nsolver = \"snopt\""))
                .find("expected one of: ipopt, nlopt"),
            std::string::npos);
  EXPECT_NE(error(replaced(kLimited, "horizon = 10", "horizon = 10\nmode = \"fast\""))
                .find("controllers[1].mode"),
            std::string::npos);
  EXPECT_NE(error(replaced(kLimited, "horizon = 10",
                           "horizon = 10\n[controllers.bounds]\n"
                           "state_lower = [0.0, 0.0]\n"
                           "state_upper = [-1.0, 1.0]"))
                .find("controllers[1].bounds.state_upper"),
            std::string::npos);
  EXPECT_NE(error(replaced(kLimited, "type = \"qlpv_nmpc\"", "type = \"mpc\""))
                .find("unknown controller type \"mpc\" (expected one of: dms, lqr, qlpv_nmpc)"),
            std::string::npos);
}

}  // namespace
}  // namespace octane::experiments
