#pragma once
/// @file
/// The tables of a sweep folder (sweep_runner.hpp's layout), merged from its complete points:
/// table.*, summary.* with repetitions, and each [[sweep.pivot]].

#include <filesystem>

#include "octane/experiments/batch/sweep_runner.hpp"

namespace octane::experiments {

/// Rebuilds sweep.json from the point folders and writes table.*, summary.* and pivot_*.
/// Throws octane::Error when `dir` holds no sweep.json.
/// Damaged points (SweepCounts::damaged, problems) are left out of the tables.
SweepCounts mergeSweep(const std::filesystem::path& dir);

/// Checks every point of the sweep folder against its point.json (files, sizes, SHA-256) without
/// running or writing anything (`octane sweep verify DIR`). Throws octane::Error when `dir` holds
/// no sweep.json.
SweepCounts verifySweep(const std::filesystem::path& dir);

}  // namespace octane::experiments
