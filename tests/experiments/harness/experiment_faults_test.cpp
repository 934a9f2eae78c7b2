// [plant.faults] and [plant.model] in experiment files, on the cart-pole with LQR: the loader's
// checks, the faults reaching the closed loop, the model mismatch, and a plant that fails.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "config_files.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"

namespace octane::experiments {
namespace {

using test::readFile;
using test::replaced;
using test::TempDir;

const char* kCartPole = R"([experiment]
name = "faults"
duration = 1.0
dt = 0.01
x0 = [0.2, 0.1, 0.0, 0.0]

[model]
type = "cart_pole"
pole_mass = 0.1
input_lower = [-20.0]
input_upper = [20.0]

[plant]
saturate_inputs = true
#PLANT

[reference]
type = "constant"

[[controllers]]
type = "lqr"
name = "LQR"
[controllers.weights]
q = [10.0, 10.0, 1.0, 1.0]
r = [0.1]
)";

std::string withPlant(const std::string& plant) { return replaced(kCartPole, "#PLANT", plant); }

ExperimentOutput run(const TempDir& dir, const std::string& text, const std::string& name) {
  Experiment e = loadExperiment(dir.write(name + ".toml", text), builtinRegistry());
  return runExperiment(e, dir.path() / name);
}

void expectLoadError(const std::string& text, const std::string& needle) {
  TempDir dir("faults_error");
  try {
    loadExperiment(dir.write("bad.toml", text), builtinRegistry());
    ADD_FAILURE() << "expected an error containing: " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ExperimentFaults, StuckActuatorFromTheFileHoldsItsValue) {
  TempDir dir("faults_stuck");
  const auto out = run(dir, withPlant(R"([[plant.faults.actuators]]
input = "cart force"
kind = "stuck"
time = 0.5
)"),
                       "stuck");
  const RunRecord& r = out.records[0];
  for (int k = 50; k < r.steps(); ++k) EXPECT_EQ(r.u_applied(0, k), r.u_applied(0, 49)) << k;
  EXPECT_NE(r.u(0, 80), r.u_applied(0, 80));
}

TEST(ExperimentFaults, MismatchedPlantDiffersFromTheNominalAndControllersKeepTheirModel) {
  TempDir dir("faults_mismatch");
  const auto nominal = run(dir, withPlant(""), "nominal");
  const std::string heavy = withPlant("[plant.model]\npole_mass = 0.3\n");
  Experiment e = loadExperiment(dir.write("heavy.toml", heavy), builtinRegistry());
  ASSERT_TRUE(e.plant_model.model);
  EXPECT_EQ(e.plant_model.input_lower[0], -20.0);  // [model]'s keys carry over
  const auto mismatched = runExperiment(e, dir.path() / "heavy");
  const Matrix& a = nominal.records[0].x;
  const Matrix& b = mismatched.records[0].x;
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_TRUE(a.col(0) == b.col(0));
  // The same override as the nominal value reproduces the nominal run bit for bit.
  const auto same = run(dir, withPlant("[plant.model]\npole_mass = 0.1\n"), "same");
  EXPECT_TRUE(same.records[0].x == a);
}

TEST(ExperimentFaults, ZeroLatencyAndZeroNoiseEqualTheFaultFreeRunBitForBit) {
  TempDir dir("faults_zero");
  const auto nominal = run(dir, withPlant(""), "nominal");
  const auto zero =
      run(dir, withPlant("[plant.faults]\nlatency = 0.0\nnoise_std = [0, 0, 0, 0]\nseed = 3\n"),
          "zero");
  EXPECT_TRUE(zero.records[0].x == nominal.records[0].x);
  EXPECT_TRUE(zero.records[0].u == nominal.records[0].u);
  const auto late = run(dir, withPlant("[plant.faults]\nlatency = 0.005\n"), "late");
  EXPECT_FALSE(late.records[0].x == nominal.records[0].x);
}

TEST(ExperimentFaults, SensorNoiseFromTheFileIsReproducible) {
  TempDir dir("faults_noise");
  const std::string noisy =
      withPlant("[plant.faults]\nnoise_std = [0.01, 0.01, 0.0, 0.0]\nseed = 5\n");
  const auto a = run(dir, noisy, "a");
  const auto b = run(dir, noisy, "b");
  EXPECT_TRUE(a.records[0].x == b.records[0].x);
  EXPECT_FALSE(a.records[0].x == a.records[0].x_measured);
  EXPECT_EQ(readFile(a.directory / "LQR" / "trajectory.csv"),
            readFile(b.directory / "LQR" / "trajectory.csv"));
}

TEST(ExperimentFaults, BadFaultKeysNameFileKeyAndExpectation) {
  expectLoadError(withPlant("[[plant.faults.actuators]]\ninput = \"force\"\n"),
                  "bad.toml:16: key 'plant.faults.actuators[0].input': unknown input \"force\" "
                  "(expected one of: cart force)");
  expectLoadError(
      withPlant("[[plant.faults.actuators]]\ninput = \"cart force\"\nkind = \"broken\"\n"),
      "plant.faults.actuators[0].kind");
  expectLoadError(withPlant("[[plant.faults.actuators]]\ninput = \"cart force\"\nscale = 0.5\n"),
                  "key 'plant.faults.actuators[0].scale': applies to kind = \"limit\" only");
  expectLoadError(
      withPlant("[[plant.faults.actuators]]\ninput = \"cart force\"\nkind = \"limit\"\n"),
      "a limit fault needs scale, or lower and upper");
  expectLoadError(withPlant("[plant.faults]\nlatency = 0.02\n"),
                  "key 'plant.faults.latency': expected a latency between 0 and the sample time "
                  "dt = 0.01 s, got 0.02 s");
  expectLoadError(withPlant("[plant.faults]\ndelay = \"compute_time\"\nlatency = 0.001\n"),
                  "plant.faults.latency");
  expectLoadError(withPlant("[plant.faults]\nnoise_std = [0.1, 0.1]\n"), "plant.faults.noise_std");
  expectLoadError(withPlant("[plant.faults]\nnoise = [0.1, 0.1, 0.1, 0.1]\n"),
                  "unknown key 'plant.faults.noise'");
  expectLoadError(withPlant("[plant.model]\npole_mas = 0.2\n"),
                  "unknown key 'plant.model.pole_mas'");
  expectLoadError(withPlant("[plant.model]\npole_mass = -0.2\n"), "plant.model.pole_mass");
  expectLoadError(withPlant("[plant.model]\ntype = \"double_integrator\"\n"),
                  "key 'plant.model': expected no type");
}

TEST(ExperimentFaults, PlantFailureEndsTheRunNamingControllerAndKey) {
  TempDir dir("faults_cvode");
  const std::string text =
      replaced(withPlant(""), "saturate_inputs = true", "saturate_inputs = true\nmax_steps = 1");
  const auto out = run(dir, text, "cvode");
  const RunRecord& r = out.records[0];
  EXPECT_EQ(r.end, RunEnd::PlantFailed);
  EXPECT_LT(r.steps(), 100);
  for (const char* needle : {"controller 'LQR'", "CV_TOO_MUCH_WORK", "max_steps = 1",
                             "raise [plant] max_steps", "rtol = 1e-10"}) {
    EXPECT_NE(r.end_message.find(needle), std::string::npos) << needle << " in " << r.end_message;
  }
  EXPECT_TRUE(out.metrics[0].plant_failed);
  const auto meta = nlohmann::json::parse(readFile(out.directory / "LQR" / "metadata.json"));
  EXPECT_EQ(meta["run"]["end"], "plant_failed");
  EXPECT_EQ(meta["run"]["end_message"], r.end_message);
  EXPECT_EQ(meta["metrics"]["plant_failed"]["value"], 1.0);
  const auto summary = nlohmann::json::parse(readFile(out.directory / "experiment.json"));
  EXPECT_EQ(summary["status"], "complete");
  EXPECT_EQ(summary["runs"][0]["end"], "plant_failed");
  EXPECT_EQ(summary["runs"][0]["non_finite_steps"], 0);
}

}  // namespace
}  // namespace octane::experiments
