#pragma once
/// @file
/// Where a result came from: the octane build (version, git revision, compiler, build type,
/// library versions) and the machine and time of a run. Written into every run's metadata.

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace octane::experiments {

struct BuildInfo {
  std::string octane_version;  ///< the CMake project version
  /// `git describe`-style revision at configure time ("<hash>" or "<hash>-dirty"); "unknown"
  /// when built outside a git checkout. Re-run CMake to refresh it after new commits.
  std::string git_revision;
  std::string build_type;  ///< CMAKE_BUILD_TYPE
  std::string compiler;    ///< e.g. "GNU 12.2.0"
  /// Library name and version: SUNDIALS (from sundials_config.h), Eigen, Ipopt, NLopt, toml11,
  /// nlohmann_json. "unknown" where the build did not record one.
  std::vector<std::pair<std::string, std::string>> libraries;
};

/// The build this binary came from.
const BuildInfo& buildInfo();

struct MachineInfo {
  std::string hostname;
  std::string cpu_model;  ///< from /proc/cpuinfo ("unknown" elsewhere)
  int cores = 0;          ///< hardware threads
};

MachineInfo machineInfo();

/// The current time in UTC, ISO 8601 ("2026-01-31T12:00:00Z").
std::string utcTimestamp();

/// {"octane": {...}, "build": {...}, "libraries": {...}, "program": {"path", "sha256"},
/// "plugins": [{"name", "path", "sha256"}, ...] (plugin_loader.hpp), "machine": {...},
/// "time": "..."}.
nlohmann::json environmentJson();

}  // namespace octane::experiments
