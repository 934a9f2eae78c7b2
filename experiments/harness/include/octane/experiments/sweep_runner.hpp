#pragma once
/// @file
/// Running a sweep (sweep.hpp) into an output folder, resumably, on worker processes; merging its
/// points into tables; writing a Slurm job-array script for it.
///
/// Layout of the output folder DIR:
/// @code
///   sweep.json                 manifest: parameters, every point (id, parameters, status, folder,
///                              timing, message), counts
///   points/<id>/config.toml    a complete point: its resolved experiment file,
///   points/<id>/point.json     its parameters and timing,
///   points/<id>/<name>/...     and the experiment's output (comparison.csv, one folder per run)
///   failed/<id>.json, .log     a failed point: message, exit status, the worker's output
///   table.csv, .md, .tex       one row per (point, controller): point, parameters, controller,
///                              the metric columns of the experiment's comparison table
///   summary.csv, .md, .tex     with repetitions: one row per (parameters, controller), metrics as
///                              medians over the repetitions, compute times also p99 and spread
///   pivot_<metric>.csv, ...    each [[sweep.pivot]]
/// @endcode
/// A point's folder appears only when the point is complete: the worker writes it under
/// points/.partial-<id>-<host>-<pid> and renames it. Every file above is written aside and
/// renamed, so a sweep killed at any moment resumes with nothing lost, repeated or half-written.

#include <filesystem>
#include <string>
#include <vector>

#include "octane/experiments/registry.hpp"
#include "octane/experiments/sweep.hpp"

namespace octane::experiments {

struct SweepRunOptions {
  std::filesystem::path output;      ///< DIR
  std::filesystem::path executable;  ///< the octane program (its `point` command runs a point)
  int jobs = 1;                      ///< worker processes
  int shard = 0;                     ///< run the points with index % shards == shard
  int shards = 1;
  bool retry_failed = false;        ///< re-run points recorded as failed
  bool quiet = false;               ///< no progress output
  double progress_interval = 60.0;  ///< s between progress lines when stderr is not a terminal
  void validate() const;
};

struct SweepCounts {
  std::size_t total = 0;
  std::size_t complete = 0;
  std::size_t failed = 0;
  std::size_t pending = 0;
  std::size_t ran = 0;       ///< points this call ran (complete or failed)
  bool interrupted = false;  ///< SIGINT/SIGTERM stopped it
  bool merged = false;       ///< the tables were written (no point pending anywhere)
};

/// Runs the points of the shard that are not complete (and, with retry_failed, the failed ones)
/// on `jobs` worker processes, one point per process, so a crashing point is recorded as failed
/// and the sweep goes on. Writes sweep.json as it goes; when no point is pending (in any shard),
/// merges the tables. Throws octane::Error for an unusable output folder (before any point runs).
SweepCounts runSweep(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                     const SweepRunOptions& options);

/// The worker: runs the point prepared in `partial` (config.toml, point.json) and renames the
/// folder to `final`. Returns the exit code.
int runSweepPoint(const std::filesystem::path& partial, const std::filesystem::path& final,
                  const ExperimentRegistry& registry);

/// Rebuilds sweep.json from the point folders and writes table.*, summary.* and pivot_*.
/// Throws octane::Error when `dir` holds no sweep.json.
SweepCounts mergeSweep(const std::filesystem::path& dir);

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

/// Writes `text` to `path` through a temporary file in the same folder and a rename.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

/// Parses RFC 4180 CSV text into rows of fields.
std::vector<std::vector<std::string>> parseCsv(const std::string& text);

}  // namespace octane::experiments
