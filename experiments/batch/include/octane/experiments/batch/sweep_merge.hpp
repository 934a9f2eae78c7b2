#pragma once
/// @file
/// The tables of a sweep folder (sweep_runner.hpp's layout), merged from its complete points:
/// table.*, summary.* with repetitions, and each [[sweep.pivot]].

#include <filesystem>

#include "octane/experiments/batch/sweep_runner.hpp"

namespace octane::experiments {

/// Rebuilds sweep.json from the point folders and writes table.*, summary.* and pivot_*.
/// Throws octane::Error when `dir` holds no sweep.json.
SweepCounts mergeSweep(const std::filesystem::path& dir);

}  // namespace octane::experiments
