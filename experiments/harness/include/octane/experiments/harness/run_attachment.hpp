#pragma once
/// @file
/// What a layer above the harness attaches to every run of an experiment file: it reads a table
/// of the file (the records layer reads [dump]), watches the controller's solves during each run
/// and adds its files and metadata to the run. The harness itself knows no dump: a program
/// registers the attachments it wants (ExperimentRegistry::addAttachment), and the loader builds
/// one per registered table.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "octane/core/solve_observer.hpp"
#include "octane/experiments/harness/config.hpp"

namespace octane::experiments {

class RunAttachment {
 public:
  virtual ~RunAttachment() = default;
  /// Before the run of `controller`, whose folder is being written at `run_dir` (it is renamed
  /// to its final place when the run is complete). Returns the observer to attach to the
  /// controller's solves for this run, or nullptr for none.
  virtual SolveObserver* beginRun(const std::string& controller,
                                  const std::filesystem::path& run_dir) = 0;
  /// After the run: adds its entries to `run` (metadata.json's "run" object) and returns the
  /// files it wrote, relative to the run folder.
  virtual std::vector<std::filesystem::path> endRun(nlohmann::json& run) = 0;

 protected:
  RunAttachment() = default;
  RunAttachment(const RunAttachment&) = default;
  RunAttachment& operator=(const RunAttachment&) = default;
};

/// What an attachment's factory knows of the experiment being loaded.
struct AttachmentContext {
  std::string experiment;        ///< [experiment] name
  std::filesystem::path source;  ///< the file it was loaded from
  std::string toml;              ///< the file as TOML text
};

/// Builds an attachment from its table of the experiment file (an empty table when the file has
/// none: defaults apply). Throws octane::Error naming the key at fault.
using AttachmentFactory = std::function<std::unique_ptr<RunAttachment>(
    ConfigNode& table, const AttachmentContext& context)>;

}  // namespace octane::experiments
