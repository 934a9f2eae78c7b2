#pragma once
/// @file
/// Writing a run to disk: the trajectory (CSV), the compute times (a separate CSV, since they
/// differ from run to run), and JSON metadata.
///
/// Trajectory files are deterministic: the same experiment gives byte-identical trajectory CSVs
/// on the same build and machine (numbers are written with "%.17g", so they round-trip exactly).
/// Compute-time files and metadata (which hold wall-clock times and the time of the run) are not.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "octane/experiments/harness/runner.hpp"

namespace octane::experiments {

/// One row per sample k = 0..N: t, the states, the state references, the inputs commanded by
/// the controller, the input references, the inputs the plant applied (after saturation, when
/// the record has them), status, iterations, residual. Headers are the model's names,
/// references suffixed "_ref", applied inputs "_applied". The last sample (t = duration) has no input: its input, status and iteration fields
/// are empty. Throws octane::Error if the file cannot be written.
void writeTrajectoryCsv(const RunRecord& record, const std::filesystem::path& path);

/// One row per step: k, t, wall-clock compute time of computeInput and the controller's own
/// breakdown (model, derivatives, solver, integrator), all in seconds.
void writeComputeTimesCsv(const RunRecord& record, const std::filesystem::path& path);

/// Writes text to a file (creating parent folders); octane::Error naming the path on failure.
void writeTextFile(const std::filesystem::path& path, const std::string& text);
/// Writes JSON indented by two spaces, with a final newline.
void writeJsonFile(const std::filesystem::path& path, const nlohmann::json& json);

/// Quotes a CSV field when it holds a comma, quote or line break (RFC 4180).
std::string csvField(const std::string& text);

}  // namespace octane::experiments
