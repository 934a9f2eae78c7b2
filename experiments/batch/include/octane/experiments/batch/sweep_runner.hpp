#pragma once
/// @file
/// Running a sweep (sweep.hpp) into an output folder, resumably, on worker processes. The tables
/// are merged by sweep_merge.hpp; slurm.hpp runs the same folder as a Slurm job array.
///
/// Layout of the output folder DIR:
/// @code
///   sweep.json                 manifest: parameters, every point (id, parameters, status, folder,
///                              timing, message), counts
///   points/<id>/config.toml    a complete point: its resolved experiment file,
///   points/<id>/point.json     its parameters, timing, runs (per controller: its run id and the
///                              point that holds it, itself or the one it is shared from) and
///                              files (size, SHA-256; written last),
///   points/<id>/runs.csv       the metrics of the runs it holds (every key, full precision),
///   claims/<id>.claim          the process running the point (host, pid; heartbeat = mtime),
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

#include "octane/experiments/harness/registry.hpp"
#include "octane/experiments/batch/sweep.hpp"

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
  /// Points whose folder does not match its point.json's file list (a file missing, cut short or
  /// changed): re-run by a sweep, never merged into the tables.
  std::size_t damaged = 0;
  std::vector<std::string> problems;  ///< per damaged point: "point <id>: <file>: <what>"
  std::size_t ran = 0;                ///< points this call ran (complete or failed)
  std::size_t runs = 0;               ///< controller runs the complete points hold (their own runs)
  std::size_t shared = 0;             ///< rows of complete points whose run another point holds
  std::size_t runs_here = 0;          ///< controller runs this call did
  bool interrupted = false;           ///< SIGINT/SIGTERM stopped it
  bool merged = false;                ///< the tables were written (no point pending anywhere)
  /// With merged: the rows of complete points whose run failed (its plant failed, its controller
  /// threw, or none of its samples succeeded), "point <id>: <controller>: <how>"; `octane sweep`
  /// then exits with 3.
  std::vector<std::string> failed_runs;
};

/// Runs the points of the shard that are not complete (and, with retry_failed, the failed ones)
/// on `jobs` worker processes, one point per process, so a crashing point is recorded as failed
/// and the sweep goes on. A point is run only under its claim (sweep_folder: claims/<id>.claim,
/// created exclusively), so any number of processes (local, Slurm tasks) may run one sweep
/// folder at once and no point runs twice; a damaged point is re-run. Writes sweep.json as it goes; when no point is pending (in any shard),
/// merges the tables. Throws octane::Error for an unusable output folder (before any point runs).
SweepCounts runSweep(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                     const SweepRunOptions& options);

/// The worker: runs the point prepared in `partial` (config.toml, point.json) and renames the
/// folder to `final`. Runs only the controllers whose run point.json's `runs` says is the point's
/// own (`from` its id); the others are shared from the points named there. Returns the exit code.
int runSweepPoint(const std::filesystem::path& partial, const std::filesystem::path& final,
                  const ExperimentRegistry& registry);

}  // namespace octane::experiments
