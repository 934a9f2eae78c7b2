// `octane replay` on the dump of a real closed-loop failure (a cart-pole whose state bound cannot
// be met), on every backend, and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "config_files.hpp"
#include "run_octane.hpp"

namespace {

using octane::experiments::test::kInfeasibleCartPoleConfig;
using octane::experiments::test::Result;
using octane::experiments::test::runOctane;
using octane::experiments::test::TempDir;

TEST(OctaneReplay, ReSolvesADumpedClosedLoopFailureOnEveryBackend) {
  TempDir dir("cli_replay");
  const auto config = dir.write("infeasible.toml", kInfeasibleCartPoleConfig);
  const Result run =
      runOctane(dir, "run '" + config.string() + "' -q -o '" + (dir.path() / "out").string() + "'");
  // No sample of the NMPC succeeded: a failed run, exit code 3 (docs/experiments.md).
  ASSERT_EQ(run.exit_code, 3) << run.err;
  EXPECT_NE(run.err.find("no sample of 'NMPC bound' succeeded"), std::string::npos) << run.err;
  // The console names the constraint at fault.
  EXPECT_NE(run.out.find("NMPC bound: 5 of 5 samples did not succeed"), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("state 'cart position' upper bound"), std::string::npos) << run.out;
  const auto dump =
      dir.path() / "out" / "infeasible_cartpole" / "NMPC_bound" / "dumps" / "sample_0.json";
  ASSERT_TRUE(std::filesystem::exists(dump));

  const Result replay = runOctane(dir, "replay '" + dump.string() + "'");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_NE(replay.out.find("QP of controller 'NMPC bound', sample 0"), std::string::npos)
      << replay.out;
  EXPECT_NE(replay.out.find("recorded (riccati_ipm): infeasible"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("replayed (riccati_ipm): infeasible"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("infeasible: state 'cart position' upper bound"), std::string::npos)
      << replay.out;
  for (const char* solver : {"sparse-kkt", "ipopt", "nlopt"}) {
    const Result other = runOctane(dir, "replay '" + dump.string() + "' --solver " + solver);
    ASSERT_EQ(other.exit_code, 0) << solver << ": " << other.err;
    EXPECT_NE(other.out.find("): infeasible"), std::string::npos) << solver << ":\n" << other.out;
  }
}

TEST(OctaneReplay, BadArgumentsAndFilesAreClearErrors) {
  TempDir dir("cli_replay_errors");
  const Result solver = runOctane(dir, "replay x.json --solver simplex");
  EXPECT_EQ(solver.exit_code, 1);
  EXPECT_NE(
      solver.err.find("--solver: expected riccati, sparse-kkt, ipopt or nlopt, got 'simplex'"),
      std::string::npos)
      << solver.err;
  const auto broken = dir.write("broken.json", "{\"format\": \"octane-qp-dump\", \"version\": 1}");
  const Result bad = runOctane(dir, "replay '" + broken.string() + "'");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("broken.json: key 'controller'"), std::string::npos) << bad.err;
  const Result missing = runOctane(dir, "replay '" + (dir.path() / "none.json").string() + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.json: cannot be opened"), std::string::npos) << missing.err;
}

}  // namespace
