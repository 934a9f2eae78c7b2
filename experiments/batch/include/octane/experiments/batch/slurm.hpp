#pragma once
/// @file
/// A sweep on a Slurm cluster: one job-array task per shard of the points, each running
/// `octane sweep --shard I/K` into the shared sweep folder (docs/experiments.md).

#include <filesystem>
#include <string>
#include <vector>

#include "octane/experiments/batch/sweep.hpp"

namespace octane::experiments {

struct SlurmOptions {
  int shards = 0;                  ///< array tasks; 0: min(points, 100)
  int parallel = 0;                ///< at most this many tasks at once (%); 0: no limit
  int jobs = 1;                    ///< worker processes per task (and --cpus-per-task)
  std::string time;                ///< --time, e.g. "01:00:00"; "" for the partition's default
  std::string memory;              ///< --mem, e.g. "4G"
  std::string partition;           ///< --partition
  std::vector<std::string> extra;  ///< more #SBATCH lines, e.g. "--account=abc"
};

/// Writes DIR/slurm/sweep.sbatch (one array task per shard, requeue-safe since points are
/// content-addressed; every task merges when it finds nothing pending) and a copy of the
/// experiment file beside it; returns the script's path.
std::filesystem::path writeSlurmScript(const SweepSpec& spec, const SlurmOptions& slurm,
                                       const std::filesystem::path& output,
                                       const std::filesystem::path& executable);

/// Submits a script written by writeSlurmScript with `sbatch --parsable` and returns the job id.
/// Throws octane::Error with sbatch's exit status when it fails.
std::string submitSlurmScript(const std::filesystem::path& script);

/// "I/K" (`--shard`): two integers with 0 <= I < K. Shards count from 0, as SLURM_ARRAY_TASK_ID
/// does in the array script (`--array=0-<K-1>`), so task I runs `--shard I/K`. Throws
/// octane::Error "--shard <text>: ..." for anything else.
struct Shard {
  int index = 0;
  int count = 1;
};
Shard parseShard(const std::string& text);

}  // namespace octane::experiments
