#pragma once
/// @file
/// The tables of a sweep folder (sweep_runner.hpp's layout), merged from its complete points:
/// table.*, summary.* with repetitions, and each [[sweep.pivot]].

#include <filesystem>
#include <vector>

#include "octane/experiments/batch/sweep_runner.hpp"

namespace octane::experiments {

/// Rebuilds sweep.json from the point folders and writes table.*, summary.* and pivot_*.
/// Throws octane::Error when `dir` holds no sweep.json.
/// Damaged points (SweepCounts::damaged, problems) are left out of the tables, and so are the
/// points that share a run from a point that is not complete. Every row is read from the point
/// that holds its run (table.* column shared_from names it when that is another point); with a
/// [table] baseline also table_relative.* (every row divided by its point's baseline row).
/// `pivots` (octane sweep merge --pivot) are checked against the sweep and added to its own.
SweepCounts mergeSweep(const std::filesystem::path& dir,
                       const std::vector<SweepPivot>& pivots = {});

/// Checks every point of the sweep folder against its point.json (files, sizes, SHA-256) without
/// running or writing anything (`octane sweep verify DIR`). Throws octane::Error when `dir` holds
/// no sweep.json.
SweepCounts verifySweep(const std::filesystem::path& dir);

/// Merges the folders of separate shards (or machines) of one sweep into `output` (which may be
/// one of them, and is created when absent): every point complete in some folder is copied in
/// (a failed one when no folder has it complete), then the tables are built as mergeSweep does.
/// The points outside the sweep that its points share runs from are copied too.
/// Throws octane::Error naming the folders when they hold different sweeps (different points).
SweepCounts mergeSweeps(const std::vector<std::filesystem::path>& dirs,
                        const std::filesystem::path& output,
                        const std::vector<SweepPivot>& pivots = {});

}  // namespace octane::experiments
