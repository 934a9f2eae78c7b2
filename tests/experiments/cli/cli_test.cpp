// End-to-end tests of the `octane` program: run as a child process, exit code and output checked.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "config_files.hpp"
#include "run_octane.hpp"

namespace {

using octane::experiments::test::kSmallConfig;
using octane::experiments::test::noSampleSucceedsConfig;
using octane::experiments::test::readFile;
using octane::experiments::test::TempDir;

using octane::experiments::test::Result;
using octane::experiments::test::runOctane;

TEST(OctaneCli, VersionAndHelp) {
  TempDir dir("cli");
  const Result v = runOctane(dir, "--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("octane ", 0), 0u) << v.out;
  const Result h = runOctane(dir, "--help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("run"), std::string::npos) << h.out;
  const Result sub = runOctane(dir, "run --help");
  EXPECT_EQ(sub.exit_code, 0);
  EXPECT_NE(sub.out.find("--output"), std::string::npos) << sub.out;
}

TEST(OctaneCli, RunsASmallExperimentIntoTheOutputFolder) {
  TempDir dir("cli");
  const auto config = dir.write("small.toml", kSmallConfig);
  const Result r = runOctane(
      dir, "run '" + config.string() + "' --output '" + (dir.path() / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto results = dir.path() / "out" / "small";
  for (const char* f : {"LQR_soft/trajectory.csv", "LQR_soft/compute_times.csv",
                        "LQR_soft/metadata.json", "LQR_stiff/trajectory.csv", "comparison.md",
                        "comparison.csv", "comparison.tex", "experiment.json"}) {
    EXPECT_TRUE(std::filesystem::exists(results / f)) << f;
  }
  EXPECT_NE(r.out.find("| LQR soft |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Results written to " + results.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find((results / "comparison.tex").string()), std::string::npos) << r.out;

  const Result quiet = runOctane(
      dir, "run '" + config.string() + "' -q -o '" + (dir.path() / "quiet").string() + "'");
  EXPECT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.out, readFile(dir.path() / "quiet" / "small" / "comparison.md"));
  EXPECT_EQ(quiet.err, "");
}

// A run that ends early (here its plant: CVODES may take one step per sample) is written and
// tabled with a note, and the exit code says so: 3, not 0 (docs/experiments.md, exit codes).
TEST(OctaneCli, ARunThatEndsEarlyExitsWithThree) {
  TempDir dir("cli_early");
  const std::string text = std::string(kSmallConfig) + "\n[plant]\nmax_steps = 1\nrtol = 1e-12\n";
  const auto config = dir.write("early.toml", text);
  const Result r =
      runOctane(dir, "run '" + config.string() + "' -q -o '" + (dir.path() / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("Note: closed loop of controller 'LQR soft'"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "small" / "comparison.md"));
}

// A run in which no sample succeeded (noSampleSucceedsConfig's "NMPC bound") completes, but it
// failed: exit code 3, named on stderr, in the metadata and in a note under the table. The same
// file without it exits 0.
TEST(OctaneCli, ARunInWhichEverySampleFailedExitsWithThree) {
  TempDir dir("cli_every_sample");
  const std::string text = noSampleSucceedsConfig();
  const auto config = dir.write("capped.toml", text);
  const Result r =
      runOctane(dir, "run '" + config.string() + "' -q -o '" + (dir.path() / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("no sample of 'NMPC bound' succeeded"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("no sample of 'LQR soft'"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("Note: NMPC bound: no sample succeeded (first status: fallback)"),
            std::string::npos)
      << r.out;
  const std::string meta = readFile(dir.path() / "out" / "small" / "NMPC_bound" / "metadata.json");
  EXPECT_NE(meta.find("\"failed_every_sample\": true"), std::string::npos) << meta;
  const std::string soft = readFile(dir.path() / "out" / "small" / "LQR_soft" / "metadata.json");
  EXPECT_NE(soft.find("\"failed_every_sample\": false"), std::string::npos) << soft;

  const auto ok = dir.write("ok.toml", std::string(kSmallConfig));
  const Result fine =
      runOctane(dir, "run '" + ok.string() + "' -q -o '" + (dir.path() / "ok").string() + "'");
  EXPECT_EQ(fine.exit_code, 0) << fine.err;
}

// A bad command-line argument is bad input like a bad file: exit code 1, with CLI11's message.
TEST(OctaneCli, ABadArgumentExitsWithOne) {
  TempDir dir("cli_bad_argument");
  const Result r = runOctane(dir, "run --no-such-option x.toml");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("--no-such-option"), std::string::npos) << r.out << r.err;
  const Result none = runOctane(dir, "");
  EXPECT_EQ(none.exit_code, 1) << none.out << none.err;
}

TEST(OctaneCli, BadInputGivesAMessageAndANonZeroExitCode) {
  TempDir dir("cli");
  std::string text = kSmallConfig;
  text.replace(text.find("r = [1.0]"), 9, "r = [1.0]\nwieght = 3");
  const auto bad = dir.write("bad.toml", text);
  const Result r = runOctane(dir, "run '" + bad.string() + "' -o '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("octane: error: bad.toml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown key 'controllers[0].weights.wieght'"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");

  const Result missing = runOctane(dir, "run '" + (dir.path() / "none.toml").string() + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.toml: no such file"), std::string::npos) << missing.err;

  const Result usage = runOctane(dir, "");
  EXPECT_NE(usage.exit_code, 0);
  EXPECT_LT(usage.exit_code, 128);  // an error exit, not a crash
  const Result unknown = runOctane(dir, "fly");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_LT(unknown.exit_code, 128);
}

TEST(OctaneCli, HostileFilesAreRefusedWithAMessageNeverACrashOrAWriteOutsideTheOutput) {
  TempDir dir("cli");
  auto run = [&](const std::string& name, const std::string& text) {
    const auto file = dir.write(name, text);
    const auto out = dir.path() / "root" / "out";
    std::filesystem::create_directories(out / "small" / "LQR_soft");
    const Result r = runOctane(dir, "run '" + file.string() + "' -q -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
    EXPECT_TRUE(std::filesystem::exists(out / "small" / "LQR_soft")) << name;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "root" / "comparison.csv")) << name;
    EXPECT_FALSE(std::filesystem::exists(out / "comparison.csv")) << name;
    return r.err;
  };
  // 100,000 nested '[' (toml11 recursed until the stack overflowed: SIGSEGV, exit 139).
  const std::string deep = run("deep.toml", "x = " + std::string(100000, '['));
  EXPECT_NE(deep.find("deep.toml:1: nested more than 64 levels deep"), std::string::npos) << deep;
  // "." and ".." named the output folder and its parent.
  for (const char* name : {"..", "."}) {
    const std::string err = run(
        "dots.toml", octane::experiments::test::replaced(kSmallConfig, "name = \"small\"",
                                                         "name = \"" + std::string(name) + "\""));
    EXPECT_NE(err.find("dots.toml: experiment: experiment.name: \"" + std::string(name) +
                       "\" is not a folder name of its own"),
              std::string::npos)
        << err;
  }
}

}  // namespace

namespace {

TEST(OctaneCli, TypesListsEveryRegisteredTypeWithItsKeys) {
  TempDir dir("cli_types");
  const Result r = runOctane(dir, "types");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* type : {"cart_pole", "double_integrator", "rover_system", "constant",
                           "waypoints", "csv", "step", "sinusoid", "optimal", "rover_load", "lqr",
                           "qlpv_nmpc", "dms", "rover_two_stage", "rover_qlpv_nmpc", "rover_dms"}) {
    EXPECT_NE(r.out.find("  " + std::string(type) + "\n"), std::string::npos) << type;
  }
  // Keys with their defaults.
  for (const char* key : {"input_lower, input_upper", "horizon = 20", "solver = \"ipopt\"",
                          "clip_to_limits", "[controllers.bounds]", "interpolation = \"linear\"",
                          "inputs = \"zero\" | \"inverse_dynamics\""}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
  }
}

}  // namespace
