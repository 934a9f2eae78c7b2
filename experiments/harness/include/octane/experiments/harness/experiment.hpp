#pragma once
/// @file
/// An experiment file (TOML) mapped onto typed settings, and its execution: one closed-loop run
/// per controller on the same plant, model, reference and initial state, each recorded to disk,
/// and one comparison table over all of them.
///
/// Schema (every key except those marked required has a default; unknown keys are errors):
/// @code
///   plugins = ["build/libquadrotor.so"]   (top level, before any table: plug-ins whose types
///                  the file uses, relative to the file's folder; plugin_loader.hpp)
///   [experiment]   name (required), duration = 10.0, dt = 0.01, output = "results",
///                  x0 (nx numbers; default: the reference state at t = 0)
///   [model]        type (required: a registered model) + the model's parameters
///   [plant]        method = "bdf" | "adams", rtol, atol, max_steps, max_step_size,
///                  saturate_inputs = false (clip inputs to the model's actuator limits)
///   [plant.model]  overrides of [model]'s keys for the plant only (model mismatch: the
///                  controllers keep [model]); no type
///   [plant.faults] noise_std, bias (nx numbers), seed = 0, delay = "fixed" | "compute_time",
///                  latency = 0 (s, <= dt); [[plant.faults.actuators]] input (an input name),
///                  kind = "lost" | "stuck" | "limit", time = 0 (s), value (stuck),
///                  scale, lower, upper (limit)
///   [reference]    type = "constant" + its keys (x, u: default zeros)
///   [metrics]      input_lower, input_upper (input bounds for the violation metrics)
///   [table]        columns = ["u_rms.force", "e_norm_rms", ...] (metric keys), baseline = a
///                  run name (adds comparison_relative.{md,csv,tex}: every value / baseline's)
///   [dump]         (with the records layer's attachment, records/dump.hpp) failures = true,
///                  every = 0, samples = [], max_files = 20: problem dumps for `octane replay`
///   [[controllers]] type (required: a registered controller), name (required, unique)
///                  + the controller's keys (for "lqr": [controllers.weights] q, r, q_terminal;
///                  [controllers.settings] infinite_horizon, horizon, dare_max_iterations,
///                  dare_tolerance)
/// @endcode

#include <filesystem>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "octane/experiments/harness/comparison_table.hpp"
#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/plant_faults.hpp"
#include "octane/experiments/harness/registry.hpp"
#include "octane/experiments/harness/run_metrics.hpp"
#include "octane/experiments/harness/run_attachment.hpp"
#include "octane/experiments/harness/runner.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

/// [experiment]
/// The most steps (duration / dt) a run may have: its record keeps every sample in memory.
inline constexpr long kMaxRunSteps = 10'000'000;

/// Why `name` cannot name a folder of results by itself ("" when it can): it must be one path
/// component (not empty, ".", "..", and without '/', '\\' or NUL).
std::string pathComponentProblem(const std::string& name);

struct ExperimentSettings {
  std::string name;                ///< also the results sub-folder; [A-Za-z0-9_.-]+
  double duration = 10.0;          ///< s
  double dt = 0.01;                ///< s
  std::string output = "results";  ///< results root, relative to the working directory
  Vector x0;                       ///< initial state (default: the reference at t = 0)
  /// Throws octane::Error naming the field.
  void validate() const;
};

/// The default comparison columns for a model's inputs: input RMS and peak, error-norm RMS and
/// final value, compute-time median/p99/max and failed steps.
std::vector<std::string> defaultTableColumns(const std::vector<std::string>& input_names);

struct Experiment {
  std::filesystem::path source;  ///< the file it was loaded from
  ExperimentSettings settings;
  solvers::CvodeSettings plant;
  bool saturate_inputs = false;  ///< [plant] saturate_inputs: the model's actuator saturation
  /// [plant.model]: the plant's own model when its parameters differ from the controllers' (its
  /// `model` is null when the plant simulates `model` itself).
  ModelInstance plant_model;
  PlantFaults faults;  ///< [plant.faults]; empty: none
  Analysis analysis;   ///< the model type's domain analysis (run may be empty)
  ModelInstance model;
  std::unique_ptr<ReferenceTrajectory> reference;
  std::vector<std::unique_ptr<Controller>> controllers;  ///< in file order, unique names
  MetricOptions metrics;
  std::vector<std::string> table_columns;  ///< metric keys
  std::string table_baseline;              ///< [table] baseline: a run name, or "" for none
  /// One per table the registry attaches (ExperimentRegistry::addAttachment), e.g. [dump]: the
  /// problem dumps of the records layer.
  std::vector<std::unique_ptr<RunAttachment>> attachments;
  nlohmann::json config;    ///< the file as parsed
  std::string config_toml;  ///< the same as TOML text (problem dumps embed it)
};

/// Reads and checks an experiment file and builds everything it describes. Throws octane::Error
/// whose message starts with the file name and names the key at fault.
/// A file with a [sweep] table is an error here (it is run by `octane sweep`, sweep.hpp).
Experiment loadExperiment(const std::filesystem::path& path, const ExperimentRegistry& registry);
/// The same from a parsed document (a sweep point); `path` names it in messages and metadata.
Experiment loadExperiment(const TomlValue& root, const std::filesystem::path& path,
                          const ExperimentRegistry& registry);
/// The file with single-value `--set KEY=VALUE` overrides applied (overrides.hpp); errors start
/// with "--set <argument>". A sweep file is refused as by loadExperiment(path, registry).
Experiment loadExperiment(const std::filesystem::path& path,
                          const std::vector<std::string>& overrides,
                          const ExperimentRegistry& registry);

/// The files and numbers an experiment produced.
struct ExperimentOutput {
  std::filesystem::path directory;  ///< <output root>/<experiment name>
  std::vector<RunRecord> records;
  std::vector<RunMetrics> metrics;
  ComparisonTable table{{}};
  std::optional<ComparisonTable> relative;   ///< present when [table] baseline is set
  std::vector<std::filesystem::path> files;  ///< every file written, in order
};

/// Runs every controller of the experiment and writes, under <output_root>/<name>/:
/// <run>/trajectory.csv, <run>/compute_times.csv, <run>/metadata.json per controller (<run> is
/// the controller name made file-safe) and comparison.md, comparison.csv, comparison.tex,
/// experiment.json. A run whose plant fails or whose controller throws (RunRecord::end) is written
/// as far as it got, marked in its metadata.json and experiment.json ("end", "end_message"), by
/// the metric plant_failed or controller_failed and by a note under the comparison tables
/// naming the controller, the time and the message; the next controller runs. Exceptions from
/// `observer` (an interrupt) and failures to write propagate.
ExperimentOutput runExperiment(Experiment& experiment, const std::filesystem::path& output_root,
                               RunObserver* observer = nullptr);

/// Per run with samples that did not succeed: how many, and the first one's time, status and
/// detail (by constraint name when the controller gives one). "" when every sample succeeded.
std::string failureSummary(const ExperimentOutput& output);

/// Whether some run ended early (its plant failed or its controller threw).
bool anyRunEndedEarly(const ExperimentOutput& output);

/// The runs in which no sample succeeded (every step's status other than success: the
/// controller never produced its own input; at least one step). Each run's metadata.json and
/// experiment.json record it as "failed_every_sample".
std::vector<std::string> runsFailingEverySample(const ExperimentOutput& output);

/// Whether some run failed: it ended early, or no sample of it succeeded. `octane run` then
/// exits with 3 (docs/experiments.md, "Exit codes").
bool anyRunFailed(const ExperimentOutput& output);

/// A file-safe version of a name: letters, digits, '-', '.' kept; everything else '_'.
std::string fileSafeName(const std::string& name);

}  // namespace octane::experiments
