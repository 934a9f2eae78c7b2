// The limits of sweeps (docs/reliability.md) and the shard numbering shared by `--shard` and the
// Slurm array script (docs/experiments.md).

#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

#include "config_files.hpp"
#include "octane/core/error.hpp"
#include "octane/experiments/batch/slurm.hpp"
#include "octane/experiments/batch/sweep.hpp"

namespace octane::experiments {
namespace {

using test::kSmallConfig;
using test::readFile;
using test::TempDir;

std::string sweepError(const std::string& sweep, const std::vector<std::string>& sets = {},
                       std::size_t max_points = kMaxSweepPoints) {
  TempDir dir("sweep_limits");
  try {
    loadSweep(dir.write("big.toml", std::string(kSmallConfig) + sweep), sets, max_points);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << sweep;
  return "";
}

TEST(SweepLimits, RepetitionsAndGridsBeyondTheLimitAreRefusedBeforeAnyPointIsMade) {
  // repetitions = 1e9 ended in std::bad_alloc after 3.9 GB.
  const std::string reps = sweepError("[sweep]\nrepetitions = 1000000000\n");
  EXPECT_NE(reps.find(": key 'sweep.repetitions': 1000000000 is more than the limit "
                      "of 100000 points (--max-points N allows more)"),
            std::string::npos)
      << reps;
  // A 1000 x 1000 grid from the command line aborted on an uncaught bad_alloc at 5.9 GB.
  std::string values = "1";
  for (int i = 2; i <= 1000; ++i) {
    values += ',';
    values += std::to_string(i);
  }
  const std::string grid = sweepError("", {"model.mass=" + values, "experiment.dt=" + values});
  EXPECT_NE(grid.find("big.toml: the sweep has 1000000 points (1000 x 1000 x 1 repetition), more "
                      "than the limit of 100000 (--max-points N allows more)"),
            std::string::npos)
      << grid;
  // Axes whose product does not fit in 64 bits.
  std::vector<std::string> sets;
  for (const char* key : {"model.mass", "experiment.dt", "experiment.duration", "model.a",
                          "model.b", "model.c", "model.d"}) {
    std::string set = key;
    set += '=';
    set += values;
    sets.push_back(set);
  }
  EXPECT_NE(sweepError("", sets).find("the sweep has too many points"), std::string::npos);
  // --max-points: fewer or more.
  EXPECT_NE(sweepError("", {"model.mass=1,2,3"}, 2).find("more than the limit of 2"),
            std::string::npos);
  TempDir dir("sweep_limits");
  const SweepSpec spec =
      loadSweep(dir.write("ok.toml", kSmallConfig), {"model.mass=" + values}, 1000);
  EXPECT_EQ(expandSweep(spec, "test").size(), 1000u);
  SweepSpec bigger = spec;
  bigger.max_points = 999;  // expandSweep checks too, for callers that build a spec themselves
  EXPECT_THROW(expandSweep(bigger, "test"), Error);
}

TEST(Shards, OptionAndArrayScriptCountFromZeroAndTogetherCoverEveryPointOnce) {
  TempDir dir("sweep_limits");
  const auto file = dir.write("s.toml", kSmallConfig);
  const SweepSpec spec = loadSweep(file, {"model.mass=1,2,3,4,5"});
  SlurmOptions slurm;
  slurm.shards = 3;
  const auto script = readFile(writeSlurmScript(spec, slurm, dir.path() / "out", "/bin/octane"));
  std::smatch array;
  ASSERT_TRUE(std::regex_search(script, array, std::regex("#SBATCH --array=(\\d+)-(\\d+)\n")));
  EXPECT_NE(script.find("--shard \"${SLURM_ARRAY_TASK_ID}/3\""), std::string::npos) << script;
  // Every task id of the array is a valid --shard, and the shards partition the points.
  std::multiset<std::size_t> covered;
  for (int task = std::stoi(array[1]); task <= std::stoi(array[2]); ++task) {
    const Shard shard = parseShard(std::to_string(task) + "/3");
    EXPECT_EQ(shard.index, task);
    for (std::size_t i = 0; i < spec.size(); ++i) {
      if (static_cast<int>(i % 3) == shard.index) covered.insert(i);
    }
  }
  EXPECT_EQ(covered, (std::multiset<std::size_t>{0, 1, 2, 3, 4}));
  for (const char* bad : {"3/3", "-1/3", "0/0", "1", "a/b", "1/2x"}) {
    EXPECT_THROW(parseShard(bad), Error) << bad;
  }
  try {
    parseShard("2/2");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("shards count from 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace octane::experiments
