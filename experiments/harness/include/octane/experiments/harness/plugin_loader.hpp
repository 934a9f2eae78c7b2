#pragma once
/// @file
/// Loading plug-ins (shared libraries made with octane_add_plugin, plugin.hpp) into a registry,
/// and the provenance of results that come from them. A plug-in is named by the top-level key
/// `plugins = ["build/libquadrotor.so"]` of an experiment file (resolved against the file's
/// folder) or by `octane ... --plugin PATH`. Loading one:
///   1. reads its ABI stamp from the file (the ELF section `.octane_plugin_abi`) and refuses a
///      plug-in built for another octane version or ABI, naming the fields that differ;
///   2. dlopen()s it (RTLD_NOW | RTLD_LOCAL; the handle stays open for the process lifetime: the
///      factories' code lives in the library); its octane symbols resolve to the program's,
///      which must export them (octane_enable_plugins in CMake);
///   3. calls its entry point with the registry, the types it adds recorded as coming from it;
///      a type it shares with the program or another plug-in is an error naming both.
/// Every failure is an octane::Error starting with "plug-in '<file>': ".

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/registry.hpp"

namespace octane::experiments {

/// A loaded plug-in.
struct PluginInfo {
  std::filesystem::path path;  ///< absolute and canonical
  std::string sha256;          ///< of the file, 64 hex digits
  std::string name;            ///< the name it was built with (octane_add_plugin), or the file's
  std::string abi;             ///< its ABI stamp
};

/// The ABI stamp of this program (OCTANE_PLUGIN_ABI_STAMP as the octane libraries were built).
std::string programPluginAbi();
/// Why a plug-in with stamp `plugin` cannot be loaded into a program with stamp `program`: the
/// fields that differ ("octane version 0.2.0 (the program: 0.1.0), eigen_max_align_bytes 64
/// (the program: 16)"); "" when they agree. `name` is not compared.
std::string pluginAbiMismatch(const std::string& program, const std::string& plugin);

/// Loads the plug-in at `path` into `registry` (see the file comment). A plug-in already loaded
/// into this registry (the same canonical path) is not loaded again: its info is returned.
PluginInfo loadPlugin(const std::filesystem::path& path, ExperimentRegistry& registry);
/// Each in order.
std::vector<PluginInfo> loadPlugins(const std::vector<std::filesystem::path>& paths,
                                    ExperimentRegistry& registry);

/// The top-level `plugins` of an experiment document (an array of paths, relative ones resolved
/// against the folder of `file`), absolute; empty without the key. octane::Error
/// "<file>:<line>: key 'plugins': ..." when it is not an array of non-empty strings.
std::vector<std::filesystem::path> pluginPaths(const TomlValue& root,
                                               const std::filesystem::path& file);
/// The same for a file, parsed first (parseTomlFile's errors).
std::vector<std::filesystem::path> pluginPaths(const std::filesystem::path& file);
/// Sets the top-level `plugins` of `root` to `paths` (absolute; an empty list removes the key),
/// so that a copy of the document (a sweep point's config.toml) names the same files from
/// anywhere.
void setPluginPaths(TomlValue& root, const std::vector<std::filesystem::path>& paths);

/// Every plug-in this process loaded, in load order.
std::vector<PluginInfo> loadedPlugins();
/// [{"name", "path", "sha256"}, ...] of loadedPlugins(): part of every run's metadata
/// (environmentJson) and of a sweep's manifest.
nlohmann::json pluginsJson();

/// SHA-256 of this process's program file (/proc/self/exe), computed once.
std::string programSha256();

/// What identifies the code behind a result, for the ids of sweep points: `revision` (the
/// octane build's git revision) alone when no plug-in is loaded; with plug-ins, the revision
/// followed by each loaded plug-in's name and SHA-256, so that a rebuilt plug-in gives new
/// points and an unchanged one resumes. `with_program` adds the program's own SHA-256: for a
/// program of one's own with types compiled into it (the `octane` program is identified by its
/// revision).
std::string provenance(const std::string& revision, bool with_program = false);

}  // namespace octane::experiments
