// End-to-end tests of `octane sweep`: worker processes, the manifest, the tables, resuming after
// SIGKILL (on the paper's horizon sweep, shortened), failures, shards and the Slurm script.

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "config_files.hpp"
#include "run_octane.hpp"
#include "octane/experiments/batch/sweep_merge.hpp"
#include "octane/experiments/batch/sweep_runner.hpp"
#include "octane/experiments/harness/files.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using octane::experiments::parseCsv;
using octane::experiments::test::kSmallConfig;
using octane::experiments::test::noSampleSucceedsConfig;
using octane::experiments::test::readFile;
using octane::experiments::test::replaced;
using octane::experiments::test::TempDir;

using octane::experiments::test::q;
using octane::experiments::test::Result;
using octane::experiments::test::runOctane;
using octane::experiments::test::withoutTimes;

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(readFile(p)); }

/// Complete point folders (points/<16 hex digits>).
std::vector<fs::path> completePoints(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "points", ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() == 16 && name.find_first_not_of("0123456789abcdef") == std::string::npos)
      out.push_back(e.path());
  }
  return out;
}

/// kSmallConfig swept over the mass (3 values); 2 controllers, so 6 table rows.
std::string smallSweep(const std::string& extra = "") {
  return std::string(kSmallConfig) + R"(
[sweep]
[[sweep.grid]]
key = "model.mass"
values = [1.0, 2.0, 4.0]
)" + extra;
}

TEST(OctaneSweep, RunsEveryPointOnWorkerProcessesWritesTheManifestAndTablesAndResumes) {
  TempDir dir("sweep_cli");
  const auto config = dir.write("small.toml", smallSweep(R"(
[[sweep.pivot]]
metric = "e_norm_rms"
rows = "model.mass"
columns = "controllers[LQR stiff].weights.r"
controller = "LQR stiff"
)"));
  const auto out = dir.path() / "out";
  const Result r =
      runOctane(dir, "sweep " + q(config) +
                         " --set 'controllers[LQR stiff].weights.r=[0.1],[1.0]' --jobs 2 -o " +
                         q(out) + " --progress-interval 0.001");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sweep: 6 points, 6 complete, 0 failed, 0 pending"), std::string::npos)
      << r.out;
  // stderr is not a terminal: one progress line per report, no carriage returns.
  EXPECT_NE(r.err.find("octane: sweep 'small': 6/6 points, 0 failed"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);

  const nlohmann::json m = readJson(out / "sweep.json");
  EXPECT_EQ(m["parameters"], nlohmann::json({"model.mass", "controllers[LQR stiff].weights.r"}));
  EXPECT_TRUE(m["repetition"].is_null());
  EXPECT_EQ(m["counts"]["complete"], 6);
  ASSERT_EQ(m["points"].size(), 6u);
  std::set<std::string> ids;
  for (const auto& p : m["points"]) {
    EXPECT_EQ(p["status"], "complete");
    const std::string id = p["id"];
    ids.insert(id);
    EXPECT_EQ(p["folder"], "points/" + id);
    EXPECT_GT(p["seconds"].get<double>(), 0.0);
    for (const char* f : {"config.toml", "point.json", "runs.csv", "small/comparison.csv",
                          "small/LQR_stiff/trajectory.csv"}) {
      EXPECT_TRUE(fs::exists(out / "points" / id / f)) << id << " " << f;
    }
  }
  EXPECT_EQ(ids.size(), 6u);
  EXPECT_EQ(m["points"][1]["parameters"]["model.mass"], 1.0);
  EXPECT_EQ(m["points"][1]["parameters"]["controllers[LQR stiff].weights.r"],
            nlohmann::json({1.0}));

  // LQR soft does not depend on LQR stiff's weights: run once per mass, shared by the other point.
  EXPECT_EQ(m["counts"]["runs"], 9);
  EXPECT_EQ(m["counts"]["shared"], 3);

  // table.csv: point, the parameters, controller, shared_from (the point whose run a shared row
  // is), the comparison table's metric columns.
  const auto table = parseCsv(readFile(out / "table.csv"));
  ASSERT_EQ(table.size(), 13u);
  const auto comparison = parseCsv(
      readFile(out / "points" / m["points"][0]["id"].get<std::string>() / "small/comparison.csv"));
  std::vector<std::string> head = {"point", "model.mass", "controllers[LQR stiff].weights.r",
                                   "controller", "shared_from"};
  head.insert(head.end(), comparison[0].begin() + 1, comparison[0].end());
  EXPECT_EQ(table[0], head);
  EXPECT_EQ(table[1][0], m["points"][0]["id"]);
  EXPECT_EQ(table[1][1], "1.0");
  EXPECT_EQ(table[1][2], "[0.1]");
  EXPECT_EQ(table[1][3], "LQR soft");
  EXPECT_EQ(table[1][4], "");
  EXPECT_EQ(table[3][4], m["points"][0]["id"]) << "point 1's LQR soft is point 0's run";
  EXPECT_EQ(std::vector<std::string>(table[1].begin() + 5, table[1].end()),
            std::vector<std::string>(comparison[1].begin() + 1, comparison[1].end()))
      << "metric values copied at full precision";
  // The heavier mass tracks worse with the same LQR weights: the table is not a copy of one point.
  const auto e_col =
      static_cast<std::size_t>(std::find(head.begin(), head.end(), "e_norm_rms") - head.begin());
  EXPECT_NE(table[1][e_col], table[9][e_col]);
  for (const char* f : {"table.md", "table.tex", "pivot_e_norm_rms.md", "pivot_e_norm_rms.csv",
                        "pivot_e_norm_rms.tex"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const auto pivot = parseCsv(readFile(out / "pivot_e_norm_rms.csv"));
  ASSERT_EQ(pivot.size(), 4u);
  EXPECT_EQ(pivot[0], (std::vector<std::string>{"model.mass", "[0.1]", "[1.0]"}));
  EXPECT_EQ(pivot[3][0], "4.0");
  EXPECT_EQ(pivot[3][2], table[12][e_col]) << "cell (mass 4, r 1.0) of LQR stiff";
  EXPECT_NE(readFile(out / "table.tex").find("\\toprule"), std::string::npos);
  EXPECT_NE(readFile(out / "table.md").find("| point | model.mass |"), std::string::npos);

  // The same command again: nothing runs, nothing changes.
  const std::string point_json =
      readFile(out / "points" / m["points"][3]["id"].get<std::string>() / "point.json");
  const std::string table_csv = readFile(out / "table.csv");
  const Result again =
      runOctane(dir, "sweep " + q(config) +
                         " --set 'controllers[LQR stiff].weights.r=[0.1],[1.0]' -o " + q(out));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("6 points (6 complete, 0 failed), running 0"), std::string::npos)
      << again.err;
  EXPECT_EQ(readFile(out / "points" / m["points"][3]["id"].get<std::string>() / "point.json"),
            point_json);
  EXPECT_EQ(readFile(out / "table.csv"), table_csv);

  // merge rebuilds the same table; a different sweep in the same folder is refused.
  const Result merged = runOctane(dir, "sweep merge " + q(out));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(readFile(out / "table.csv"), table_csv);
  const Result other =
      runOctane(dir, "sweep " + q(config) +
                         " --set 'controllers[LQR stiff].weights.r=[0.1],[2.0]' -o " + q(out));
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.err.find("holds a different sweep"), std::string::npos) << other.err;
}

TEST(OctaneSweep, AFailingPointIsRecordedWithItsMessageAndTheSweepGoesOn) {
  TempDir dir("sweep_cli");
  // A latency longer than the sample is rejected by the loader; each value is fine with the other
  // axis at its first value (the up-front check passes), only the last point's combination
  // (dt = 0.005 s, latency = 0.01 s) fails, when its worker loads it. (A plant that fails inside
  // a run does not fail the point: that run ends early and says so, docs/experiments.md.)
  const auto config = dir.write("small.toml", std::string(kSmallConfig) + R"(
[sweep]
[[sweep.grid]]
key = "experiment.dt"
values = [0.01, 0.005]
[[sweep.grid]]
key = "plant.faults.latency"
values = [0.0, 0.01]
)");
  const auto out = dir.path() / "out";
  const Result r = runOctane(dir, "sweep " + q(config) + " --jobs 2 -o " + q(out));
  EXPECT_EQ(r.exit_code, 3) << r.err;  // some points failed
  EXPECT_NE(r.out.find("sweep: 4 points, 3 complete, 1 failed, 0 pending"), std::string::npos)
      << r.out;
  const nlohmann::json m = readJson(out / "sweep.json");
  for (int i : {0, 1, 2}) EXPECT_EQ(m["points"][i]["status"], "complete") << i;
  ASSERT_EQ(m["points"][3]["status"], "failed");
  const std::string message = m["points"][3]["message"];
  EXPECT_NE(message.find("octane: error:"), std::string::npos) << message;
  EXPECT_NE(r.err.find("point 3 (" + m["points"][3]["id"].get<std::string>() + ") failed"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out / "points" / m["points"][3]["id"].get<std::string>()));
  EXPECT_TRUE(fs::exists(out / "failed" / (m["points"][3]["id"].get<std::string>() + ".log")));
  EXPECT_EQ(parseCsv(readFile(out / "table.csv")).size(), 7u)
      << "the complete points' two runs each";

  // A re-run leaves the failure alone; --retry-failed runs it again.
  const auto failed = out / "failed" / (m["points"][3]["id"].get<std::string>() + ".json");
  const std::string before = readFile(failed);
  const Result again = runOctane(dir, "sweep " + q(config) + " -o " + q(out));
  EXPECT_NE(again.err.find("running 0"), std::string::npos) << again.err;
  EXPECT_EQ(readFile(failed), before);
  const Result retry = runOctane(dir, "sweep " + q(config) + " --retry-failed -o " + q(out));
  EXPECT_NE(retry.err.find("running 1"), std::string::npos) << retry.err;
  EXPECT_NE(readFile(failed), before);
}

// A point whose run failed (noSampleSucceedsConfig's "NMPC bound": no sample succeeded) is
// complete and tabled, but the sweep's exit code says a run failed: 3, with the point and
// the controller named. The bound that the NMPC can meet gives exit code 0.
TEST(OctaneSweep, APointWithAFailedRunExitsWithThree) {
  TempDir dir("sweep_failed_run");
  const std::string text = noSampleSucceedsConfig();
  const auto config = dir.write("bound.toml", text);
  const auto out = dir.path() / "out";
  const Result r =
      runOctane(dir, "sweep " + q(config) + " --set model.mass=2.0,4.0 -q -o " + q(out));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("2 complete, 0 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(": NMPC bound: failed_every_sample"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(": LQR soft: "), std::string::npos) << r.out;

  const auto ok = dir.write("ok.toml", replaced(text, "state_upper = [0.5, inf]", ""));
  const Result fine =
      runOctane(dir, "sweep " + q(ok) + " --set model.mass=2.0,4.0 -q -o " + q(dir.path() / "ok"));
  EXPECT_EQ(fine.exit_code, 0) << fine.out << fine.err;
}

TEST(OctaneSweep, BadInputIsReportedBeforeAnyPointRuns) {
  TempDir dir("sweep_cli");
  const auto config = dir.write("small.toml", smallSweep());
  const Result bad_value =
      runOctane(dir, "sweep " + q(config) + " --set model.mass=1,-1 -o " + q(dir.path() / "a"));
  EXPECT_EQ(bad_value.exit_code, 1);
  EXPECT_NE(bad_value.err.find(
                "octane: error: --set model.mass=1,-1: sweep key model.mass = -1: small.toml"),
            std::string::npos)
      << bad_value.err;
  EXPECT_FALSE(fs::exists(dir.path() / "a"));
  dir.write("file", "x");
  const Result bad_output =
      runOctane(dir, "sweep " + q(config) + " -o " + q(dir.path() / "file" / "sub"));
  EXPECT_EQ(bad_output.exit_code, 1);
  EXPECT_NE(
      bad_output.err.find("--output " + (dir.path() / "file" / "sub").string() + ": cannot create"),
      std::string::npos)
      << bad_output.err;
  const Result bad_shard =
      runOctane(dir, "sweep " + q(config) + " --shard 2/2 -o " + q(dir.path() / "b"));
  EXPECT_EQ(bad_shard.exit_code, 1);
  EXPECT_NE(bad_shard.err.find("--shard 2/2: expected I/K with 0 <= I < K; shards count from 0, "
                               "as SLURM_ARRAY_TASK_ID does in the array script (the shards of 2 "
                               "are 0/2 to 1/2)"),
            std::string::npos)
      << bad_shard.err;
  const Result no_file = runOctane(dir, "sweep");
  EXPECT_NE(no_file.exit_code, 0);
  EXPECT_LT(no_file.exit_code, 128);
  const Result not_a_sweep = runOctane(dir, "sweep merge " + q(dir.path()));
  EXPECT_EQ(not_a_sweep.exit_code, 1);
  EXPECT_NE(not_a_sweep.err.find("no sweep.json"), std::string::npos) << not_a_sweep.err;
  // `octane run` on a sweep file, and with a multi-value --set.
  const Result run_sweep = runOctane(dir, "run " + q(config) + " -o " + q(dir.path() / "c"));
  EXPECT_EQ(run_sweep.exit_code, 1);
  EXPECT_NE(run_sweep.err.find("this file is a sweep; run it with `octane sweep"),
            std::string::npos)
      << run_sweep.err;
  const auto plain = dir.write("plain.toml", kSmallConfig);
  const Result multi =
      runOctane(dir, "run " + q(plain) + " --set model.mass=1,2 -o " + q(dir.path() / "c"));
  EXPECT_EQ(multi.exit_code, 1);
  EXPECT_NE(multi.err.find("several values make a sweep"), std::string::npos) << multi.err;
}

TEST(OctaneSweep, LogsGetAProgressLineWhileALongPointRuns) {
  TempDir dir("sweep_cli");
  const auto config = dir.write(
      "long.toml",
      octane::experiments::test::replaced(
          octane::experiments::test::replaced(kSmallConfig, "duration = 1.0", "duration = 60.0"),
          "dt = 0.01", "dt = 0.002"));
  const Result r = runOctane(
      dir, "sweep " + q(config) + " --progress-interval 0.05 -o " + q(dir.path() / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t lines = 0;
  for (std::size_t at = r.err.find("0/1 points, 0 failed, 1 running"); at != std::string::npos;
       at = r.err.find("0/1 points, 0 failed, 1 running", at + 1)) {
    ++lines;
  }
  EXPECT_GE(lines, 2u) << r.err;
}

/// smallSweep() times two initial states (6 points), written to DIR/small.toml and run whole
/// into DIR/whole; returns the file.
fs::path sixPointSweepRunWhole(const TempDir& dir) {
  const auto config = dir.write(
      "small.toml",
      smallSweep("[[sweep.grid]]\nkey = \"experiment.x0\"\nvalues = [[1.0, 0.0], [0.0, 1.0]]\n"));
  EXPECT_EQ(
      runOctane(dir, "sweep " + q(config) + " --jobs 2 -q -o " + q(dir.path() / "whole")).exit_code,
      0);
  return config;
}

TEST(OctaneSweep, ShardsTogetherGiveTheWholeSweepAndTheLastOneMerges) {
  TempDir dir("sweep_cli");
  const auto config = sixPointSweepRunWhole(dir);
  const auto whole = dir.path() / "whole";
  const auto sharded = dir.path() / "sharded";
  const Result first = runOctane(dir, "sweep " + q(config) + " --shard 0/2 -q -o " + q(sharded));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("Other shards have points pending"), std::string::npos) << first.out;
  EXPECT_FALSE(fs::exists(sharded / "table.csv"));
  EXPECT_EQ(completePoints(sharded).size(), 3u);
  EXPECT_EQ(runOctane(dir, "sweep merge " + q(sharded)).exit_code, 4)
      << "merge says points are pending";
  fs::remove(sharded / "table.csv");
  fs::remove(sharded / "table.md");
  fs::remove(sharded / "table.tex");
  const Result second = runOctane(dir, "sweep " + q(config) + " --shard 1/2 -q -o " + q(sharded));
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("Tables: "), std::string::npos) << second.out;
  EXPECT_EQ(withoutTimes(sharded / "table.csv"), withoutTimes(whole / "table.csv"));
  EXPECT_EQ(withoutTimes(sharded / "table.csv").size(), 13u);
}

TEST(OctaneSweep, ShardsRunInSeparateFoldersMergeIntoOneWithTheWholeSweepsTable) {
  TempDir dir("sweep_cli");
  const auto config = sixPointSweepRunWhole(dir);
  const auto whole = dir.path() / "whole";
  // The shards of the array script's tasks 0 and 1, each on a machine of its own.
  std::string shards;
  for (int task = 0; task < 2; ++task) {
    const auto folder = dir.path() / ("machine" + std::to_string(task));
    const Result r = runOctane(
        dir, "sweep " + q(config) + " --shard " + std::to_string(task) + "/2 -q -o " + q(folder));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(completePoints(folder).size(), 3u);
    shards += " " + q(folder);
  }
  const auto merged = dir.path() / "merged";
  const Result m = runOctane(dir, "sweep merge" + shards + " --output " + q(merged));
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.out.find("6 points, 6 complete, 0 failed, 0 pending"), std::string::npos) << m.out;
  EXPECT_EQ(completePoints(merged).size(), 6u);
  EXPECT_EQ(withoutTimes(merged / "table.csv"), withoutTimes(whole / "table.csv"));
  // Merging again (the output among the inputs) changes nothing; one folder still merges alone.
  ASSERT_EQ(runOctane(dir, "sweep merge" + shards + " " + q(merged) + " -o " + q(merged)).exit_code,
            0);
  EXPECT_EQ(withoutTimes(merged / "table.csv"), withoutTimes(whole / "table.csv"));
  EXPECT_EQ(runOctane(dir, "sweep merge " + q(merged)).exit_code, 0);
  // Folders of another sweep are refused, naming both; several folders need --output.
  const auto other = dir.path() / "other";
  ASSERT_EQ(
      runOctane(dir, "sweep " + q(config) + " --set experiment.duration=0.5 -q -o " + q(other))
          .exit_code,
      0);
  const Result mixed =
      runOctane(dir, "sweep merge " + q(whole) + " " + q(other) + " -o " + q(dir.path() / "mixed"));
  EXPECT_EQ(mixed.exit_code, 1);
  EXPECT_NE(mixed.err.find(other.string() + " and " + whole.string() +
                           " are folders of different sweeps"),
            std::string::npos)
      << mixed.err;
  EXPECT_FALSE(fs::exists(dir.path() / "mixed" / "sweep.json"));
  const Result no_output = runOctane(dir, "sweep merge" + shards);
  EXPECT_EQ(no_output.exit_code, 1);
  EXPECT_NE(no_output.err.find("several folders need --output DIR"), std::string::npos)
      << no_output.err;
}

TEST(OctaneSweep, TooManyPointsAreRefusedBeforeAnyRunsUnlessMaxPointsAllowsThem) {
  TempDir dir("sweep_cli");
  std::string values = "[1.0";
  for (int i = 2; i <= 1000; ++i) values += ",\n" + std::to_string(i) + ".0";
  values += "]";
  const auto config =
      dir.write("grid.toml",
                std::string(kSmallConfig) +
                    "\n[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = " + values +
                    "\n[[sweep.grid]]\nkey = \"experiment.duration\"\nvalues = " + values + "\n");
  const Result big = runOctane(dir, "sweep " + q(config) + " -q -o " + q(dir.path() / "big"));
  EXPECT_EQ(big.exit_code, 1) << big.err;
  EXPECT_NE(big.err.find("grid.toml: the sweep has 1000000 points (1000 x 1000 x 1 repetition), "
                         "more than the limit of 100000 (--max-points N allows more)"),
            std::string::npos)
      << big.err;
  EXPECT_FALSE(fs::exists(dir.path() / "big"));
  const auto small = dir.write("small.toml", smallSweep());
  const Result refused =
      runOctane(dir, "sweep " + q(small) + " --max-points 2 -q -o " + q(dir.path() / "s"));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("3 points (3 x 1 repetition), more than the limit of 2"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(runOctane(dir, "sweep " + q(small) + " --max-points 3 -q -o " + q(dir.path() / "s"))
                .exit_code,
            0);
}

TEST(OctaneSweep, RepetitionsAggregateTimingToMedianAndP99) {
  TempDir dir("sweep_cli");
  const std::string text =
      std::string(kSmallConfig) +
      "\n[sweep]\nrepetitions = 3\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = [1.0, 2.0]\n";
  const auto file = dir.write("rep.toml", text);
  const auto out = dir.path() / "out";
  const Result r = runOctane(dir, "sweep " + q(file) + " --jobs 2 -q -o " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = readJson(out / "sweep.json");
  EXPECT_EQ(m["repetition"], "repetition");
  EXPECT_EQ(m["parameters"], nlohmann::json({"model.mass", "repetition"}));
  const auto summary = parseCsv(readFile(out / "summary.csv"));
  ASSERT_EQ(summary.size(), 5u);  // 2 masses x 2 controllers
  const auto& head = summary[0];
  EXPECT_EQ(head[0], "model.mass");
  EXPECT_EQ(head[1], "controller");
  EXPECT_EQ(head[2], "repetitions");
  EXPECT_NE(std::find(head.begin(), head.end(), "compute_median.p99"), head.end());
  EXPECT_NE(std::find(head.begin(), head.end(), "compute_median.spread"), head.end());
  EXPECT_EQ(summary[1][2], "3");
  // The deterministic metrics agree over the repetitions: their median is every repetition's value.
  const auto table = parseCsv(readFile(out / "table.csv"));
  const auto col =
      static_cast<std::size_t>(std::find(head.begin(), head.end(), "e_norm_rms") - head.begin());
  const auto tcol = static_cast<std::size_t>(
      std::find(table[0].begin(), table[0].end(), "e_norm_rms") - table[0].begin());
  EXPECT_DOUBLE_EQ(std::stod(summary[1][col]), std::stod(table[1][tcol]));
}

TEST(OctaneSweep, WritesASlurmArrayScript) {
  TempDir dir("sweep_cli");
  const auto config = dir.write("small.toml", smallSweep());
  const auto out = dir.path() / "out";
  const Result r = runOctane(dir, "sweep " + q(config) +
                                      " --set experiment.duration=0.5 --only 'LQR soft' "
                                      "--zip 'plant.rtol,plant.atol=1e-8:1e-10,1e-9:1e-11' "
                                      "--slurm --slurm-shards 2 "
                                      "--slurm-parallel 1 --slurm-time 00:10:00 --slurm-mem 1G "
                                      "--slurm-option=--account=abc -o " +
                                      q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string script = readFile(out / "slurm" / "sweep.sbatch");
  for (const char* line :
       {"#SBATCH --array=0-1%1\n", "#SBATCH --time=00:10:00\n", "#SBATCH --mem=1G\n",
        "#SBATCH --account=abc\n", "#SBATCH --requeue\n", " --set 'experiment.duration=0.5'",
        " --only 'LQR soft'", " --zip 'plant.rtol,plant.atol=1e-8:1e-10,1e-9:1e-11'",
        "--shard \"${SLURM_ARRAY_TASK_ID}/2\""}) {
    EXPECT_NE(script.find(line), std::string::npos) << line << "\n" << script;
  }
  EXPECT_EQ(readFile(out / "slurm" / "small.toml"), readFile(config)) << "the job reads a copy";
  EXPECT_FALSE(fs::exists(out / "points")) << "--slurm without --submit runs nothing";
}

TEST(OctaneRun, SetOverridesAKeyAndLongRunsReportProgressInLogs) {
  TempDir dir("sweep_cli");
  const auto plain = dir.write("plain.toml", kSmallConfig);
  const Result r = runOctane(
      dir, "run " + q(plain) +
               " --set model.mass=3 --set experiment.name=heavy --progress-interval 0.0000001 -o " +
               q(dir.path() / "out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto meta = readJson(dir.path() / "out" / "heavy" / "LQR_soft" / "metadata.json");
  EXPECT_EQ(meta["config"]["model"]["mass"], 3);
  EXPECT_TRUE(
      std::regex_search(r.err, std::regex("octane: LQR soft: step [0-9]+/100 \\([0-9]+%\\)")))
      << r.err;
  const Result bad =
      runOctane(dir, "run " + q(plain) + " --set model.masss=3 -o " + q(dir.path() / "out"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("unknown key 'model.masss'"), std::string::npos) << bad.err;
}

TEST(OctaneRun, AFolderHoldsOnlyThisRunsFoldersAndSaysWhetherItIsComplete) {
  TempDir dir("run_hygiene");
  const auto out = dir.path() / "out";
  const auto first = dir.write("a.toml", kSmallConfig);
  ASSERT_EQ(runOctane(dir, "run " + q(first) + " -q -o " + q(out)).exit_code, 0);
  fs::create_directories(out / "small" / "notes");  // not the experiment's: left alone
  const auto renamed = dir.write(
      "b.toml", octane::experiments::test::replaced(kSmallConfig, "LQR soft", "LQR gentle"));
  const Result r = runOctane(dir, "run " + q(renamed) + " -q -o " + q(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "small" / "LQR_soft"))
      << "the renamed controller's old folder is gone";
  EXPECT_TRUE(fs::exists(out / "small" / "LQR_gentle" / "trajectory.csv"));
  EXPECT_TRUE(fs::exists(out / "small" / "notes"));
  const auto summary = readJson(out / "small" / "experiment.json");
  EXPECT_EQ(summary["status"], "complete");
  EXPECT_EQ(summary["folders"], nlohmann::json({"LQR_gentle", "LQR_stiff"}));
  EXPECT_EQ(summary["runs"].size(), 2u);

  // An unusable output folder is reported before anything runs.
  dir.write("file", "x");
  const Result bad = runOctane(dir, "run " + q(first) + " -o " + q(dir.path() / "file"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("results folder '" + (dir.path() / "file" / "small").string() +
                         "': cannot be created"),
            std::string::npos)
      << bad.err;
}

TEST(OctaneRun, SigintEndsWithAMessageAndAFolderMarkedIncomplete) {
  TempDir dir("run_sigint");
  const auto config = dir.write(
      "long.toml",
      octane::experiments::test::replaced(
          octane::experiments::test::replaced(kSmallConfig, "duration = 1.0", "duration = 400.0"),
          "dt = 0.01", "dt = 0.001"));
  const auto out = dir.path() / "out";
  const auto err = dir.path() / "err.txt";
  const std::string command = std::string("exec '") + OCTANE_CLI + "' run " + q(config) + " -o " +
                              q(out) + " >/dev/null 2>" + q(err);
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ),
            0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(out / "small" / "experiment.json") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string message = readFile(err);
  EXPECT_NE(message.find("octane: interrupted at step "), std::string::npos) << message;
  EXPECT_NE(message.find("\"status\": \"incomplete\""), std::string::npos) << message;
  const auto summary = readJson(out / "small" / "experiment.json");
  EXPECT_EQ(summary["status"], "incomplete");
  EXPECT_NE(summary["error"].get<std::string>().find("interrupted"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "small" / "comparison.csv"))
      << "no table of an incomplete experiment";
}

TEST(OctaneSweep, SigintStopsTheWorkersAndLeavesTheirPointsPending) {
  TempDir dir("sweep_sigint");
  const auto config = dir.write(
      "long.toml",
      octane::experiments::test::replaced(
          octane::experiments::test::replaced(smallSweep(), "duration = 1.0", "duration = 30.0"),
          "dt = 0.01", "dt = 0.002"));
  const auto out = dir.path() / "out";
  const std::string command = std::string("exec '") + OCTANE_CLI + "' sweep " + q(config) +
                              " --jobs 2 -q -o " + q(out) + " >/dev/null 2>&1";
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ),
            0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (completePoints(out).empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const nlohmann::json m = readJson(out / "sweep.json");
  ASSERT_LT(m["counts"]["complete"].get<int>(), 3) << "interrupted midway";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(m["counts"]["failed"], 0) << "interrupted points are not failures";
  EXPECT_GT(m["counts"]["pending"].get<int>(), 0);
  for (const auto& e : fs::directory_iterator(out / "points")) {
    EXPECT_EQ(e.path().filename().string().rfind(".partial-", 0), std::string::npos)
        << "left over: " << e.path();
  }
}

// The issue's acceptance test: the paper's horizon sweep (shortened: 0.2 s, horizons 5 and 10),
// killed with SIGKILL midway and run again, gives the same table as one uninterrupted run.
TEST(OctaneSweep, PaperHorizonsKilledWithSigkillResumesToTheSameTable) {
  TempDir dir("sweep_kill");
  const std::string config =
      std::string(OCTANE_SOURCE_DIR) + "/experiments/configs/paper_horizons.toml";
  const std::string sets = " --set experiment.duration=0.2 --set 'controllers[NMPC].horizon=5,10'";
  const auto whole = dir.path() / "whole";
  const Result r = runOctane(dir, "sweep '" + config + "'" + sets + " --jobs 2 -q -o " + q(whole));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t total = readJson(whole / "sweep.json")["points"].size();
  ASSERT_EQ(total, 4u);

  const auto killed = dir.path() / "killed";
  const std::string command = std::string("exec '") + OCTANE_CLI + "' sweep '" + config + "'" +
                              sets + " --jobs 2 -q -o " + q(killed) + " >/dev/null 2>&1";
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ),
            0);
  // Kill as soon as the first point is complete, while others are running.
  std::size_t at_kill = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline) {
    at_kill = completePoints(killed).size();
    if (at_kill >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it could be killed";
  ASSERT_GE(at_kill, 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the workers die with it
  const std::size_t complete = completePoints(killed).size();
  ASSERT_LT(complete, total) << "killed midway";
  // Every point folder on disk is whole.
  for (const auto& p : completePoints(killed)) {
    EXPECT_TRUE(fs::exists(p / "point.json")) << p;
    EXPECT_TRUE(fs::exists(p / "paper_horizons" / "comparison.csv")) << p;
    EXPECT_TRUE(fs::exists(p / "paper_horizons" / "NMPC" / "signals.csv")) << p;
  }
  const Result resumed =
      runOctane(dir, "sweep '" + config + "'" + sets + " --jobs 2 -o " + q(killed));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("running " + std::to_string(total - complete)), std::string::npos)
      << resumed.err;
  EXPECT_EQ(withoutTimes(killed / "table.csv"), withoutTimes(whole / "table.csv"));
  EXPECT_EQ(withoutTimes(killed / "table.csv").size(), total + 1);
  for (const auto& e : fs::directory_iterator(killed / "points")) {
    EXPECT_EQ(e.path().filename().string().rfind(".partial-", 0), std::string::npos)
        << "left over: " << e.path();
  }
  EXPECT_TRUE(fs::exists(killed / "pivot_load_error_position_rms.md"));
  EXPECT_EQ(readFile(killed / "pivot_load_error_position_rms.csv"),
            readFile(whole / "pivot_load_error_position_rms.csv"));
}

}  // namespace
