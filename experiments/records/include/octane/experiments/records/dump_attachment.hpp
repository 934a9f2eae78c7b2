#pragma once
/// @file
/// The [dump] table of experiment files: the problem dumps of every run, attached to the harness
/// through ExperimentRegistry::addAttachment (builtinRegistry() does it). Each run writes its
/// dumps to <run>/dumps/sample_<k>.json and lists them in metadata.json under run.dumps.
///
/// @code
///   [dump]   failures = true, every = 0, samples = [], max_files = 20
/// @endcode

#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/registry.hpp"
#include "octane/experiments/records/dump.hpp"

namespace octane::experiments {

/// Reads [dump] (an empty table: the defaults); octane::Error naming the key at fault.
DumpSettings readDumpSettings(ConfigNode& table);

/// Registers [dump] with `registry`.
void addDumpAttachment(ExperimentRegistry& registry);

}  // namespace octane::experiments
