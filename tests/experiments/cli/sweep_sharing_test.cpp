// Sweeps that do only the work asked (docs/experiments.md, "Shared runs"): a point runs only the
// controllers whose run no earlier point has, the others' rows are shared (table column
// shared_from) and equal an unshared run's to the digit; resuming, damage, shards and merges with
// shared runs; --only, --zip and --pivot.

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "config_files.hpp"
#include "octane/experiments/harness/files.hpp"
#include "run_octane.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using octane::experiments::parseCsv;
using octane::experiments::test::kSmallConfig;
using octane::experiments::test::q;
using octane::experiments::test::readFile;
using octane::experiments::test::replaced;
using octane::experiments::test::Result;
using octane::experiments::test::runOctane;
using octane::experiments::test::TempDir;
using octane::experiments::test::withoutTimes;
using Table = std::vector<std::vector<std::string>>;

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(readFile(p)); }

/// The controller runs on disk: every trajectory.csv below DIR/points.
std::size_t runsOnDisk(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir / "points", ec)) {
    if (e.path().filename() == "trajectory.csv") ++n;
  }
  return n;
}

std::vector<std::string> pointIds(const fs::path& dir) {
  std::vector<std::string> ids;
  const nlohmann::json manifest = readJson(dir / "sweep.json");
  for (const auto& p : manifest["points"]) ids.push_back(p["id"]);
  return ids;
}

std::size_t column(const Table& t, const std::string& name) {
  const auto it = std::find(t[0].begin(), t[0].end(), name);
  EXPECT_NE(it, t[0].end()) << name;
  return static_cast<std::size_t>(it - t[0].begin());
}

/// kSmallConfig swept over LQR stiff's horizon (3 points): LQR soft is the same at every point.
std::string horizonSweep(double duration = 1.0, const std::string& extra = "") {
  std::string text =
      replaced(kSmallConfig, "duration = 1.0", "duration = " + std::to_string(duration));
  text += extra;
  text += "\n[sweep]\n[[sweep.grid]]\nkey = \"controllers[LQR stiff].settings.horizon\"\n";
  text += "values = [50, 100, 200]\n";
  return text;
}

TEST(SweepSharing, AnUnchangedControllerRunsOnceAndItsRowIsSharedAndExact) {
  TempDir dir("sweep_sharing");
  // The baseline is the shared controller: the relative rows of points 1 and 2 divide by the run
  // of point 0.
  const auto config =
      dir.write("h.toml", horizonSweep(1.0, "\n[table]\nbaseline = \"LQR soft\"\n"));
  const auto out = dir.path() / "out";
  const Result r = runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(runsOnDisk(out), 4u) << "LQR stiff 3 times, LQR soft once (not 6 runs)";
  EXPECT_NE(r.out.find("runs: 4 controller runs in the complete points, 2 rows shared from another "
                       "point's run; 4 runs here"),
            std::string::npos)
      << r.out;
  const nlohmann::json m = readJson(out / "sweep.json");
  EXPECT_EQ(m["counts"]["runs"], 4);
  EXPECT_EQ(m["counts"]["shared"], 2);
  const auto ids = pointIds(out);
  ASSERT_EQ(ids.size(), 3u);
  // Each point's point.json and manifest entry say where each controller's run is.
  for (std::size_t i = 0; i < 3; ++i) {
    const nlohmann::json point = readJson(out / "points" / ids[i] / "point.json");
    ASSERT_EQ(point["runs"].size(), 2u);
    EXPECT_EQ(point["runs"][0]["controller"], "LQR soft");
    EXPECT_EQ(point["runs"][0]["from"], ids[0]) << i;
    EXPECT_EQ(point["runs"][1]["from"], ids[i]) << i;
    EXPECT_EQ(m["points"][i]["runs"], point["runs"]);
    EXPECT_EQ(fs::exists(out / "points" / ids[i] / "small" / "LQR_soft"), i == 0);
  }

  // A row per point per controller, the shared ones marked with the point whose run it is.
  const Table table = withoutTimes(out / "table.csv");
  ASSERT_EQ(table.size(), 7u);
  EXPECT_EQ(table[0][0], "point");
  EXPECT_EQ(table[0][2], "controller");
  EXPECT_EQ(table[0][3], "shared_from");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(table[1 + 2 * i][2], "LQR soft");
    EXPECT_EQ(table[1 + 2 * i][3], i == 0 ? "" : ids[0]) << i;
    EXPECT_EQ(table[2 + 2 * i][3], "") << "LQR stiff runs at every point";
  }
  EXPECT_NE(readFile(out / "table.md").find("| controller | shared_from |"), std::string::npos);

  // The same metrics, to the digit, as the point run on its own (octane run of its config.toml).
  const fs::path alone = dir.path() / "alone";
  const Result single =
      runOctane(dir, "run " + q(out / "points" / ids[2] / "config.toml") + " -q -o " + q(alone));
  ASSERT_EQ(single.exit_code, 0) << single.err;
  const auto unshared = [&](const char* file) {
    const auto rows = parseCsv(readFile(alone / "small" / file));
    Table kept;
    for (const auto& row : rows) {
      std::vector<std::string> k;
      for (std::size_t c = 0; c < row.size(); ++c) {
        if (rows[0][c].rfind("compute_", 0) != 0) k.push_back(row[c]);
      }
      kept.push_back(k);
    }
    return kept;
  };
  const Table comparison = unshared("comparison.csv");
  ASSERT_EQ(comparison.size(), 3u);
  for (std::size_t k = 1; k < comparison[0].size(); ++k) {
    const std::size_t c = column(table, comparison[0][k]);
    EXPECT_EQ(table[5][c], comparison[1][k]) << "shared LQR soft, " << comparison[0][k];
    EXPECT_EQ(table[6][c], comparison[2][k]) << "LQR stiff, " << comparison[0][k];
  }
  // Relative to the baseline, which point 2 shares from point 0.
  const Table relative = withoutTimes(out / "table_relative.csv");
  const Table expected = unshared("comparison_relative.csv");
  ASSERT_EQ(relative.size(), 7u);
  for (std::size_t k = 1; k < expected[0].size(); ++k) {
    const std::size_t c = column(relative, expected[0][k]);
    EXPECT_EQ(relative[6][c], expected[2][k]) << expected[0][k];
    EXPECT_EQ(relative[5][c], expected[1][k]) << expected[0][k];
  }

  // A pivot over the shared rows, added to the finished sweep by merge (nothing runs).
  const Result pivot = runOctane(
      dir, "sweep merge " + q(out) +
               " --pivot 'e_norm_rms:controllers[LQR stiff].settings.horizon:model.mass@LQR soft'");
  EXPECT_EQ(pivot.exit_code, 1) << "model.mass is not swept";
  EXPECT_NE(pivot.err.find("'model.mass' is not a swept parameter (expected one of: "
                           "controllers[LQR stiff].settings.horizon)"),
            std::string::npos)
      << pivot.err;
  EXPECT_EQ(runsOnDisk(out), 4u);
}

TEST(SweepSharing, PivotsWorkOnSharedRowsFromTheCommandLineAndOnMerge) {
  TempDir dir("sweep_sharing");
  const auto config = dir.write("h.toml", horizonSweep());
  const auto out = dir.path() / "out";
  const std::string soft = " --set 'controllers[LQR soft].weights.r=[1.0],[0.5]'";
  const Result r =
      runOctane(dir, "sweep " + q(config) + soft +
                         " --pivot 'e_norm_rms:controllers[LQR stiff].settings.horizon:"
                         "controllers[LQR soft].weights.r@LQR soft' --jobs 2 -q -o " +
                         q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(runsOnDisk(out), 5u) << "3 horizons of LQR stiff, 2 weights of LQR soft (not 12)";
  const Table pivot = parseCsv(readFile(out / "pivot_e_norm_rms.csv"));
  ASSERT_EQ(pivot.size(), 4u);
  EXPECT_EQ(pivot[0], (std::vector<std::string>{"controllers[LQR stiff].settings.horizon", "[1.0]",
                                                "[0.5]"}));
  EXPECT_NE(pivot[1][1], pivot[1][2]);
  for (std::size_t row = 2; row < 4; ++row) {
    EXPECT_EQ(pivot[row][1], pivot[1][1]) << "LQR soft does not depend on the horizon";
    EXPECT_EQ(pivot[row][2], pivot[1][2]);
  }
  // Re-pivoted on merge: LQR stiff's metric; kept in sweep.json.
  const Result merged = runOctane(
      dir, "sweep merge " + q(out) +
               " --pivot 'e_norm_final:controllers[LQR stiff].settings.horizon:controllers[LQR "
               "soft].weights.r@LQR stiff'");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const Table stiff = parseCsv(readFile(out / "pivot_e_norm_final.csv"));
  ASSERT_EQ(stiff.size(), 4u);
  EXPECT_EQ(stiff[1][1], stiff[1][2]) << "LQR stiff does not depend on LQR soft's weight";
  EXPECT_NE(stiff[1][1], stiff[3][1]);
  EXPECT_EQ(readJson(out / "sweep.json")["pivots"].size(), 2u);
  // Bad pivots are clear errors, before anything runs.
  const Result metric =
      runOctane(dir, "sweep " + q(config) + soft +
                         " --pivot 'e_rms:controllers[LQR stiff].settings.horizon:controllers[LQR "
                         "soft].weights.r@LQR soft' -o " +
                         q(dir.path() / "bad"));
  EXPECT_EQ(metric.exit_code, 1);
  EXPECT_NE(metric.err.find("metric 'e_rms' is not a table column (expected one of [table] "
                            "columns: u_rms."),
            std::string::npos)
      << metric.err;
  const Result controller = runOctane(
      dir, "sweep " + q(config) + soft +
               " --pivot 'e_norm_rms:controllers[LQR stiff].settings.horizon:controllers[LQR "
               "soft].weights.r@LQR firm' -o " +
               q(dir.path() / "bad"));
  EXPECT_EQ(controller.exit_code, 1);
  EXPECT_NE(controller.err.find("expected controller = one of: LQR soft, LQR stiff"),
            std::string::npos)
      << controller.err;
  const Result syntax = runOctane(dir, "sweep merge " + q(out) + " --pivot e_norm_rms:model.mass");
  EXPECT_EQ(syntax.exit_code, 1);
  EXPECT_NE(syntax.err.find("--pivot e_norm_rms:model.mass: expected METRIC:ROWS:COLUMNS"),
            std::string::npos)
      << syntax.err;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

TEST(SweepSharing, KilledAndResumedWithSharedRunsGivesTheSameTableAndRunsEachRunOnce) {
  TempDir dir("sweep_sharing");
  // Long enough per point (about a second) to be killed midway.
  const auto config = dir.write("h.toml", replaced(horizonSweep(30.0), "dt = 0.01", "dt = 0.002"));
  const auto whole = dir.path() / "whole";
  ASSERT_EQ(runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(whole)).exit_code, 0);
  const auto killed = dir.path() / "killed";
  const std::string command = std::string("exec '") + OCTANE_CLI + "' sweep " + q(config) +
                              " --jobs 1 -q -o " + q(killed) + " >/dev/null 2>&1";
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ),
            0);
  // Killed once the first point (the owner of LQR soft's run) is complete.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && runsOnDisk(killed) < 2) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it could be killed";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the worker dies with it
  const std::size_t before = runsOnDisk(killed);
  ASSERT_LT(before, 4u) << "killed midway";
  const Result resumed = runOctane(dir, "sweep " + q(config) + " --jobs 2 -o " + q(killed));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(runsOnDisk(killed), 4u) << "each run once, across the kill";
  EXPECT_EQ(withoutTimes(killed / "table.csv"), withoutTimes(whole / "table.csv"));
  EXPECT_EQ(runOctane(dir, "sweep verify " + q(killed)).exit_code, 0);
}

TEST(SweepSharing, ADamagedOwnerKeepsItsDependentsUnpublishedUntilItIsReRun) {
  TempDir dir("sweep_sharing");
  const auto config = dir.write("h.toml", horizonSweep());
  const auto out = dir.path() / "out";
  ASSERT_EQ(runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(out)).exit_code, 0);
  const Table table = withoutTimes(out / "table.csv");
  const auto ids = pointIds(out);
  const fs::path shared = out / "points" / ids[0] / "small" / "LQR_soft" / "trajectory.csv";
  const std::string text = readFile(shared);
  std::ofstream(shared, std::ios::binary | std::ios::trunc) << text.substr(0, text.size() / 2);

  const Result verify = runOctane(dir, "sweep verify " + q(out));
  EXPECT_EQ(verify.exit_code, 5) << verify.out;
  EXPECT_NE(verify.out.find("3 damaged"), std::string::npos) << verify.out;
  EXPECT_NE(verify.out.find("point " + ids[1] + ": the run of 'LQR soft' is shared from point " +
                            ids[0] + ", which is damaged"),
            std::string::npos)
      << verify.out;
  const Result merged = runOctane(dir, "sweep merge " + q(out));
  EXPECT_EQ(merged.exit_code, 4);
  EXPECT_EQ(withoutTimes(out / "table.csv").size(), 1u) << "no row whose source is damaged";
  // A resume re-runs the owner only; the dependents' own runs are whole.
  const Result rerun = runOctane(dir, "sweep " + q(config) + " -q -o " + q(out));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
  EXPECT_NE(rerun.out.find("1 ran here"), std::string::npos) << rerun.out;
  EXPECT_EQ(withoutTimes(out / "table.csv"), table);
  EXPECT_EQ(runsOnDisk(out), 4u);
}

TEST(SweepSharing, ShardsInSeparateFoldersShareRunsAcrossTheMerge) {
  TempDir dir("sweep_sharing");
  const auto config = dir.write("h.toml", horizonSweep());
  const auto whole = dir.path() / "whole";
  ASSERT_EQ(runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(whole)).exit_code, 0);
  std::string shards;
  for (int task = 0; task < 2; ++task) {
    const auto folder = dir.path() / ("machine" + std::to_string(task));
    const Result r = runOctane(
        dir, "sweep " + q(config) + " --shard " + std::to_string(task) + "/2 -q -o " + q(folder));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    shards += " " + q(folder);
  }
  // Shard 1 holds point 1, whose LQR soft is point 0's (shard 0): it ran only LQR stiff, and
  // its rows wait for point 0.
  EXPECT_EQ(runsOnDisk(dir.path() / "machine0"), 3u);
  EXPECT_EQ(runsOnDisk(dir.path() / "machine1"), 1u);
  EXPECT_EQ(runOctane(dir, "sweep merge " + q(dir.path() / "machine1")).exit_code, 4);
  EXPECT_EQ(readJson(dir.path() / "machine1" / "sweep.json")["points"][1]["status"], "pending");
  const auto merged = dir.path() / "merged";
  const Result m = runOctane(dir, "sweep merge" + shards + " --output " + q(merged));
  ASSERT_EQ(m.exit_code, 0) << m.out << m.err;
  EXPECT_EQ(withoutTimes(merged / "table.csv"), withoutTimes(whole / "table.csv"));
  EXPECT_EQ(runOctane(dir, "sweep verify " + q(merged)).exit_code, 0);
}

TEST(SweepSharing, OnlyRunsTheNamedControllersAndAFullSweepLaterReusesTheirRuns) {
  TempDir dir("sweep_sharing");
  const auto config = dir.write("h.toml", horizonSweep());
  const auto out = dir.path() / "out";
  const Result only = runOctane(dir, "sweep " + q(config) + " --only 'LQR soft' -q -o " + q(out));
  ASSERT_EQ(only.exit_code, 0) << only.err;
  EXPECT_EQ(runsOnDisk(out), 1u) << "LQR soft once";
  const Table soft = withoutTimes(out / "table.csv");
  ASSERT_EQ(soft.size(), 4u);
  const auto only_ids = pointIds(out);
  // The whole sweep in the same folder runs only LQR stiff: LQR soft's run is the --only sweep's.
  const Result full = runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(out));
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_NE(full.out.find("; 3 runs here"), std::string::npos) << full.out;
  EXPECT_EQ(runsOnDisk(out), 4u);
  const Table table = withoutTimes(out / "table.csv");
  ASSERT_EQ(table.size(), 7u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(table[1 + 2 * i][3], only_ids[0]) << "from the --only sweep's first point";
    EXPECT_EQ(std::vector<std::string>(table[1 + 2 * i].begin() + 4, table[1 + 2 * i].end()),
              std::vector<std::string>(soft[1 + i].begin() + 4, soft[1 + i].end()));
  }
  // Merged into another folder, the --only sweep's point comes along.
  const auto copy = dir.path() / "copy";
  const Result merged = runOctane(dir, "sweep merge " + q(out) + " -o " + q(copy));
  ASSERT_EQ(merged.exit_code, 0) << merged.out << merged.err;
  EXPECT_EQ(withoutTimes(copy / "table.csv"), table);
  // An unknown name is an error listing the controllers; `octane run --only` too.
  const Result bad =
      runOctane(dir, "sweep " + q(config) + " --only 'LQR firm' -o " + q(dir.path() / "bad"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--only LQR firm: no controller of that name (controllers: LQR soft, LQR "
                         "stiff)"),
            std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
  const auto plain = dir.write("plain.toml", kSmallConfig);
  const Result run =
      runOctane(dir, "run " + q(plain) + " --only 'LQR stiff' -q -o " + q(dir.path() / "run"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir.path() / "run" / "small" / "LQR_stiff" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir.path() / "run" / "small" / "LQR_soft"));
  const Result run_bad =
      runOctane(dir, "run " + q(plain) + " --only Nope -q -o " + q(dir.path() / "run"));
  EXPECT_EQ(run_bad.exit_code, 1);
  EXPECT_NE(run_bad.err.find("--only Nope: no controller of that name (controllers: LQR soft, LQR "
                             "stiff)"),
            std::string::npos)
      << run_bad.err;
}

TEST(SweepSharing, ZipMovesKeysTogetherFromTheCommandLine) {
  TempDir dir("sweep_sharing");
  const auto config = dir.write("plain.toml", kSmallConfig);
  const auto out = dir.path() / "out";
  const Result r =
      runOctane(dir, "sweep " + q(config) +
                         " --zip 'model.mass,experiment.x0=1.0:[1.0, 0.0],3.0:[0.0, 1.0]'" +
                         " --set experiment.duration=0.5 --jobs 2 -q -o " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = readJson(out / "sweep.json");
  EXPECT_EQ(m["parameters"], nlohmann::json({"model.mass", "experiment.x0"}));
  ASSERT_EQ(m["points"].size(), 2u) << "zipped, not a 2 x 2 grid";
  EXPECT_EQ(m["points"][1]["parameters"]["model.mass"], 3.0);
  EXPECT_EQ(m["points"][1]["parameters"]["experiment.x0"], nlohmann::json({0.0, 1.0}));
  EXPECT_EQ(m["zip"].size(), 1u);
  const Result bad = runOctane(dir, "sweep " + q(config) +
                                        " --zip 'model.mass,experiment.x0=1.0,3.0:[0.0, 1.0]' -o " +
                                        q(dir.path() / "bad"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--zip model.mass,experiment.x0=1.0,3.0:[0.0, 1.0]: value '1.0': expected "
                         "2 values separated by ':', one per key, got 1"),
            std::string::npos)
      << bad.err;
  const Result value =
      runOctane(dir, "sweep " + q(config) +
                         " --zip 'model.mass,experiment.x0=1.0:[1.0, 0.0],-1.0:[0.0, 1.0]' -o " +
                         q(dir.path() / "bad"));
  EXPECT_EQ(value.exit_code, 1);
  EXPECT_NE(value.err.find("--zip model.mass,experiment.x0=1.0:[1.0, 0.0],-1.0:[0.0, 1.0]: sweep "
                           "key model.mass = -1.0, experiment.x0 = [0.0,1.0]: "),
            std::string::npos)
      << value.err;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

}  // namespace
