#include "octane/experiments/harness/config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "config_files.hpp"
#include "octane/core/error.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/experiment.hpp"

namespace octane::experiments {
namespace {

using test::kSmallConfig;
using test::replaced;
using test::TempDir;

/// The message of the octane::Error thrown by loading `text` (fails the test if none is thrown).
std::string loadError(const std::string& text, const std::string& file = "bad.toml") {
  TempDir dir("config");
  const auto path = dir.write(file, text);
  try {
    loadExperiment(path, builtinRegistry());
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

TEST(ExperimentConfig, LoadsTheTypedSettings) {
  TempDir dir("config");
  const Experiment e = loadExperiment(dir.write("small.toml", kSmallConfig), builtinRegistry());
  EXPECT_EQ(e.settings.name, "small");
  EXPECT_DOUBLE_EQ(e.settings.duration, 1.0);
  EXPECT_DOUBLE_EQ(e.settings.dt, 0.01);
  EXPECT_EQ(e.settings.output, "results");  // default
  EXPECT_DOUBLE_EQ(e.settings.x0[0], 1.0);
  EXPECT_EQ(e.model.model->nx(), 2);
  ASSERT_EQ(e.controllers.size(), 2u);
  EXPECT_EQ(e.controllers[1]->name(), "LQR stiff");
  EXPECT_DOUBLE_EQ(e.plant.rtol, solvers::CvodeSettings{}.rtol);
  EXPECT_EQ(e.table_columns, defaultTableColumns({"force"}));
  EXPECT_EQ(e.config["model"]["mass"], 2.0);
  EXPECT_EQ(e.config["controllers"][1]["settings"]["horizon"], 200);
}

TEST(ExperimentConfig, UnknownKeyNamesTheFullPathAndTheExpectedKeys) {
  const std::string msg =
      loadError(replaced(kSmallConfig, "weights = { q", "wieght = { q"), "cartpole_lqr.toml");
  EXPECT_NE(msg.find("cartpole_lqr.toml:"), std::string::npos) << msg;
  // The missing required table is reported first, since it is read before the unknown-key check.
  EXPECT_NE(msg.find("controllers[1].weights"), std::string::npos) << msg;

  const std::string typo = loadError(
      replaced(kSmallConfig, "settings = { infinite", "wieght = 1\nsettings = { infinite"),
      "cartpole_lqr.toml");
  EXPECT_NE(typo.find("cartpole_lqr.toml:"), std::string::npos) << typo;
  EXPECT_NE(typo.find("unknown key 'controllers[1].wieght' (expected one of: type, name, weights, "
                      "settings, clip_to_limits)"),
            std::string::npos)
      << typo;
  const std::string nested = loadError(replaced(kSmallConfig, "r = [1.0]", "r = [1.0]\nrr = 2"));
  EXPECT_NE(nested.find("unknown key 'controllers[0].weights.rr'"), std::string::npos) << nested;
  const std::string top = loadError(std::string(kSmallConfig) + "\n[plantt]\nrtol = 1e-6\n");
  EXPECT_NE(top.find("unknown key 'plantt'"), std::string::npos) << top;
}

TEST(ExperimentConfig, WrongTypeNamesKeyExpectationAndValue) {
  const std::string msg = loadError(replaced(kSmallConfig, "duration = 1.0", "duration = \"1 s\""));
  EXPECT_NE(msg.find("bad.toml:4: key 'experiment.duration': expected a number, got the string "
                     "\"1 s\""),
            std::string::npos)
      << msg;
  const std::string vec = loadError(replaced(kSmallConfig, "x0 = [1.0, 0.0]", "x0 = [1.0]"));
  EXPECT_NE(vec.find("key 'experiment.x0': expected an array of 2 numbers, got 1"),
            std::string::npos)
      << vec;
  const std::string entry = loadError(replaced(kSmallConfig, "q = [1.0, 0.1]", "q = [1.0, true]"));
  EXPECT_NE(entry.find("key 'controllers[0].weights.q'"), std::string::npos) << entry;
  const std::string flag =
      loadError(replaced(kSmallConfig, "infinite_horizon = false", "infinite_horizon = 0"));
  EXPECT_NE(flag.find("key 'controllers[1].settings.infinite_horizon': expected a boolean"),
            std::string::npos)
      << flag;
}

TEST(ExperimentConfig, NegativeDtAndOtherBadValues) {
  const std::string msg = loadError(replaced(kSmallConfig, "dt = 0.01", "dt = -0.01"));
  EXPECT_NE(msg.find("bad.toml:5: key 'experiment.dt': expected a positive number, got -0.01"),
            std::string::npos)
      << msg;
  const std::string multiple = loadError(replaced(kSmallConfig, "dt = 0.01", "dt = 0.3"));
  EXPECT_NE(multiple.find("bad.toml: experiment: run settings duration: expected a whole multiple"),
            std::string::npos)
      << multiple;
  const std::string r = loadError(replaced(kSmallConfig, "r = [1.0]", "r = [0.0]"));
  EXPECT_NE(r.find("key 'controllers[0].weights.r': expected entries > 0"), std::string::npos) << r;
  const std::string model = loadError(replaced(kSmallConfig, "double_integrator", "tripple"));
  EXPECT_NE(model.find("key 'model.type': unknown model type \"tripple\" (expected one of: "
                       "cart_pole, double_integrator, urdf)"),
            std::string::npos)
      << model;
  const std::string ctrl = loadError(replaced(kSmallConfig, "type = \"lqr\"", "type = \"lqg\""));
  EXPECT_NE(ctrl.find("key 'controllers[0].type': unknown controller type \"lqg\""),
            std::string::npos)
      << ctrl;
  const std::string dup = loadError(replaced(kSmallConfig, "LQR stiff", "LQR soft"));
  EXPECT_NE(dup.find("key 'controllers[1].name': expected a unique controller name"),
            std::string::npos)
      << dup;
  const std::string missing = loadError(replaced(kSmallConfig, "name = \"small\"\n", ""));
  EXPECT_NE(missing.find("missing key 'experiment.name' (expected a string)"), std::string::npos)
      << missing;
  const std::string column =
      loadError(std::string(kSmallConfig) + "\n[table]\ncolumns = [\"u_rms.forse\"]\n");
  EXPECT_NE(column.find("table.columns: comparison table: unknown metric key 'u_rms.forse'"),
            std::string::npos)
      << column;
  const std::string plant = loadError(std::string(kSmallConfig) + "\n[plant]\nmethod = \"rk4\"\n");
  EXPECT_NE(plant.find("key 'plant.method': expected one of: bdf, adams; got \"rk4\""),
            std::string::npos)
      << plant;
}

TEST(ExperimentConfig, MissingFileAndSyntaxError) {
  try {
    loadExperiment("/nonexistent/folder/missing.toml", builtinRegistry());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/folder/missing.toml: no such file (expected a TOML experiment file)");
  }
  const std::string syntax = loadError("[experiment\nname = 1\n");
  EXPECT_NE(syntax.find("bad.toml: TOML syntax error"), std::string::npos) << syntax;
}

}  // namespace
}  // namespace octane::experiments

namespace octane::experiments {
namespace {

// toml11 reads out of bounds when it reports invalid UTF-8 inside a literal string (found by
// fuzzing): the loader rejects invalid UTF-8 before toml11 sees it, naming the line.
TEST(ConfigUtf8, InvalidUtf8IsAnErrorNamingTheLine) {
  try {
    parseTomlText("[experiment]\n'na\xff\xfeme' = 1\n", "bad.toml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:2: not valid UTF-8"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(parseTomlText("x = \"\xc3\"", "cut.toml"), Error);        // a cut sequence
  EXPECT_THROW(parseTomlText("x = \"\xed\xa0\x80\"", "s.toml"), Error);  // a surrogate
  EXPECT_NO_THROW(parseTomlText("x = \"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\"", "ok.toml"));
}

}  // namespace
}  // namespace octane::experiments
