#pragma once
/// @file
/// Reading a state back from a recorded trajectory: `octane run`'s trajectory.csv (a header line
/// "t,<state names>,...", then one row per sample) or any CSV of that shape (lines starting with
/// '#' are comments), e.g. to start an open-loop solve, a benchmark or a test from a state a
/// closed loop reached.

#include <filesystem>

#include "octane/core/types.hpp"

namespace octane::experiments {

/// The nx states of the row whose t (first column) is nearest to `t`, which must be within
/// 1e-6 s of it. Throws octane::Error naming the file (and the line) when it cannot be opened,
/// a row has fewer than 1 + nx numbers or a cell of them is not a number, or no row is at t.
Vector recordedStateAt(const std::filesystem::path& file, double t, int nx);

}  // namespace octane::experiments
