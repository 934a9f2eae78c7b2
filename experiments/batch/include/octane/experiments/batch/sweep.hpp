#pragma once
/// @file
/// Sweeps: one experiment file run at many points of a parameter space. A `[sweep]` table in the
/// file (or `--set KEY=V1,V2,...` on the command line) names the keys to vary; every point is the
/// file with those keys set, a fully resolved experiment of its own, named by a content hash.
///
/// @code
///   [sweep]
///   repetitions = 3                       # each point 3 times (timing statistics)
///   [[sweep.grid]]                        # axes multiply; the first varies slowest
///   key = "controllers[NMPC].horizon"     # any key of the file, dotted; [i] or [name] picks
///   values = [5, 10, 20, 40]              # an element of an array of tables
///   [[sweep.grid]]                        # several keys moving together (zip), one label each
///   name = "weighting"
///   keys = ["controllers[NMPC].weights.contact_moment", "controllers[NMPC].weights.contact_force"]
///   values = [[1.0, 1.0], [100.0, 10.0]]
///   labels = ["plain", "contact"]
///   [[sweep.grid]]                        # an explicit list of points (each a table of keys)
///   points = [{ "model.mass" = 1.0, "experiment.dt" = 0.01 }, { "model.mass" = 2.0 }]
///   [[sweep.pivot]]                       # a metric by one parameter against another
///   metric = "e_norm_rms"
///   rows = "controllers[NMPC].horizon"
///   columns = "weighting"
/// @endcode

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/overrides.hpp"
#include "octane/experiments/harness/registry.hpp"

namespace octane::experiments {

/// One axis of a sweep: one or more keys that take their values together.
struct SweepAxis {
  std::string name;                 ///< column name; "" gives one column per key
  std::vector<std::string> keys;    ///< keys the axis sets (a points axis: the union)
  std::vector<std::string> labels;  ///< per value, when the axis is named
  /// values[v] is the v-th value: one (key, value) per key it sets.
  std::vector<std::vector<std::pair<std::string, TomlValue>>> values;
  std::string where;  ///< "file:line: " of its definition, for messages
  /// The table columns of the axis: its name, or its keys.
  std::vector<std::string> columns() const;
};

struct SweepPivot {
  std::string metric;      ///< a metric key of the tables
  std::string rows;        ///< a parameter (column) name
  std::string columns;     ///< another parameter
  std::string controller;  ///< the run; may be empty when the experiment has one controller
};

/// A pivot from the command line: "METRIC:ROWS:COLUMNS" or "METRIC:ROWS:COLUMNS@CONTROLLER"
/// (the ':' and '@' inside [...] of a key belong to the key). Throws octane::Error "--pivot
/// <argument>: ..." when a field is missing or empty.
SweepPivot parsePivot(const std::string& argument);

/// Checks a pivot against a sweep's parameters, its controllers and its table's metric keys;
/// throws octane::Error starting with `at` and naming what is wrong and what was expected.
void checkPivot(const SweepPivot& pivot, const std::vector<std::string>& parameters,
                const std::vector<std::string>& controllers,
                const std::vector<std::string>& metrics, const std::string& at);

/// The most points a sweep may have unless `octane sweep --max-points N` allows more: each point
/// is a process, a folder and a row of sweep.json, which is rewritten as points finish.
inline constexpr std::size_t kMaxSweepPoints = 100000;

/// A sweep read from an experiment file and the command line.
struct SweepSpec {
  std::filesystem::path source;  ///< the experiment file
  std::string file;              ///< its name, for messages
  TomlValue base;                ///< the file without [sweep], single-value --set applied
  std::vector<SweepAxis> axes;   ///< the file's, then the command line's
  int repetitions = 1;
  std::vector<SweepPivot> pivots;
  std::vector<std::string> set_arguments;    ///< the --set arguments as given (for Slurm scripts)
  std::vector<std::string> zip_arguments;    ///< the --zip arguments as given (addZipAxis)
  std::vector<std::string> pivot_arguments;  ///< the --pivot arguments as given
  /// --only: the controllers every point keeps (by name, in the file's order); empty: all.
  std::vector<std::string> only;
  std::size_t max_points = kMaxSweepPoints;  ///< the most points it may have (--max-points)

  /// The parameter columns in sweep order; "repetition" last when repetitions > 1.
  std::vector<std::string> parameters() const;
  /// The number of points (product of the axis lengths times the repetitions; SIZE_MAX when
  /// that does not fit).
  std::size_t size() const;
  /// Throws octane::Error naming the file, the axis lengths and the limit when size() >
  /// max_points.
  void checkSize() const;
};

/// The name of the repetition parameter.
inline constexpr const char* kRepetitionKey = "repetition";

/// Reads `path`'s [sweep] (optional) and applies `set_arguments` ("KEY=V" overrides the base
/// file, "KEY=V1,V2,..." adds an axis). Checks the syntax; throws octane::Error with the file,
/// line and key. A file with neither [sweep] nor a multi-value --set is a sweep of one point.
/// More than `max_points` points (repetitions included) are refused before any is made.
SweepSpec loadSweep(const std::filesystem::path& path,
                    const std::vector<std::string>& set_arguments,
                    std::size_t max_points = kMaxSweepPoints);
/// The same for a file already parsed (`path` names it in messages).
SweepSpec loadSweep(TomlValue root, const std::filesystem::path& path,
                    const std::vector<std::string>& set_arguments,
                    std::size_t max_points = kMaxSweepPoints);

/// Adds `--zip KEY1,KEY2,...=V1a:V2a:...,V1b:V2b:...` as an axis of several keys that move
/// together (as [[sweep.grid]] keys = [...]): its values are separated by the commas outside
/// brackets, braces and quotes, and each value holds one value per key separated by the ':' outside
/// them, each read as a --set value. Throws octane::Error "--zip <argument>: ...".
void addZipAxis(SweepSpec& spec, const std::string& argument);

/// Adds a --pivot argument (parsePivot) to the sweep's pivots.
void addPivotArgument(SweepSpec& spec, const std::string& argument);

/// Keeps only the controllers named in `only` (in the file's order) in `config` and drops a
/// [table] baseline that is not among them. Throws octane::Error "--only NAME: no controller of
/// that name (controllers: ...)" for a name the file does not have.
void selectControllers(TomlValue& config, const std::vector<std::string>& only);

/// One controller run of a point. A run's identity is what determines its result: the point's
/// resolved experiment without [table], experiment.output and the other [[controllers]] (every
/// other table enters: experiment, model, plant, reference, metrics, dump, ... and the
/// controller's own table), its repetition and the build revision. A point runs only the
/// controllers whose run no earlier point (in sweep order) has; the others are shared.
struct SweepPointRun {
  std::string controller;  ///< its name
  std::string id;          ///< runId(), 16 hex digits
  std::size_t owner = 0;   ///< the first point (index) in sweep order with this run
};

/// One point: the parameters (column -> value, in sweep order) and the resolved experiment.
struct SweepPoint {
  std::size_t index = 0;
  std::string id;                     ///< content hash, 16 hex digits
  std::string sweep_id;               ///< the id the point has without --only (== id without it)
  nlohmann::ordered_json parameters;  ///< column -> value (labels for named axes)
  int repetition = 0;
  TomlValue config;                 ///< the experiment file of this point
  std::vector<SweepPointRun> runs;  ///< one per controller, in the file's order
};

/// Every point, the last axis varying fastest, repetitions fastest of all.
/// `revision` (the build's git revision, or provenance(): with the plug-ins' SHA-256,
/// harness/plugin_loader.hpp) enters every point's and run's id.
std::vector<SweepPoint> expandSweep(const SweepSpec& spec, const std::string& revision);

/// The identity of the run of `config`'s controller number `controller` (SweepPointRun): SHA-256
/// of the canonical JSON of the experiment without [table], experiment.output and the other
/// controllers, the repetition and `revision`; first 16 hex digits. "" when the config has no
/// such controller table.
std::string runId(const TomlValue& config, std::size_t controller, int repetition,
                  const std::string& revision);

/// Loads the experiment with each value of each axis (the others at their first value), before
/// anything runs, so a bad key or value is reported at once: "<file>:<line>: sweep key '<key>' =
/// <value>: <the loader's message>". Also checks the pivots against the parameters and the
/// experiment's controllers and table columns.
void validateSweep(const SweepSpec& spec, const ExperimentRegistry& registry);

/// The content hash of a point: SHA-256 (OpenSSL) over the build revision, the repetition and
/// the resolved config as canonical JSON (sorted keys; `experiment.output` left out, since the
/// folder is chosen on the command line, and `plugins`, which enter through `revision`), first 16
/// hex digits.
std::string pointId(const TomlValue& config, int repetition, const std::string& revision);

/// The experiment as TOML text (a point's config.toml); numbers round-trip exactly.
std::string formatToml(const TomlValue& config);

/// Where `octane sweep` writes when no --output is given: [experiment] output / name of the base
/// file, as `octane run` would.
std::filesystem::path defaultSweepOutput(const SweepSpec& spec);

}  // namespace octane::experiments
