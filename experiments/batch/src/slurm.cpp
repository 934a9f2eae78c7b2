#include "octane/experiments/batch/slurm.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/files.hpp"
#include "octane/experiments/harness/plugin_loader.hpp"
#include "sweep_folder.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;
using sweep_folder::checkWritableFolder;

namespace {

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace

fs::path writeSlurmScript(const SweepSpec& spec, const SlurmOptions& slurm, const fs::path& output,
                          const fs::path& executable) {
  const std::size_t n = spec.size();
  int shards = slurm.shards > 0 ? slurm.shards : static_cast<int>(std::min<std::size_t>(n, 100));
  if (shards < 1) shards = 1;
  if (slurm.jobs < 1) throw Error("--jobs: expected a positive number of worker processes");
  if (slurm.parallel < 0) throw Error("--slurm-parallel: expected a number >= 0");
  checkWritableFolder(output);
  const fs::path out = fs::absolute(output);
  const fs::path folder = out / "slurm";
  fs::create_directories(folder / "logs");
  // The job reads a copy of the file, so that editing the original cannot change a running sweep.
  const fs::path copy = folder / spec.file;
  const std::vector<fs::path> plugins = pluginPaths(spec.base, spec.source);
  if (plugins.empty()) {
    writeFileAtomically(copy, readTextFile(spec.source));
  } else {
    // The copy names the plug-ins (the file's and --plugin's) by absolute paths, which resolve
    // from the copy's folder too.
    TomlValue file = parseTomlFile(spec.source);
    setPluginPaths(file, plugins);
    writeFileAtomically(copy, formatToml(file));
  }
  const nlohmann::json name_json =
      tomlToJson(spec.base).value("experiment", nlohmann::json::object()).value("name", "sweep");
  std::string s = "#!/bin/bash\n";
  s += "# Written by `octane sweep --slurm`: one array task per shard of the sweep's points. "
       "Points\n";
  s += "# are content-addressed, so a requeued or resubmitted task skips what is complete. Every "
       "task\n";
  s += "# merges the tables when it finds no point pending (or run `octane sweep merge DIR`).\n";
  s += "#SBATCH --job-name=octane-" + name_json.get<std::string>() + "\n";
  s += "#SBATCH --array=0-" + std::to_string(shards - 1) +
       (slurm.parallel > 0 ? "%" + std::to_string(slurm.parallel) : "") + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(slurm.jobs) + "\n";
  if (!slurm.time.empty()) s += "#SBATCH --time=" + slurm.time + "\n";
  if (!slurm.memory.empty()) s += "#SBATCH --mem=" + slurm.memory + "\n";
  if (!slurm.partition.empty()) s += "#SBATCH --partition=" + slurm.partition + "\n";
  for (const auto& e : slurm.extra) s += "#SBATCH " + e + "\n";
  s += "#SBATCH --requeue\n";
  s += "#SBATCH --open-mode=append\n";
  s += "#SBATCH --output=" + (folder / "logs" / "%A_%a.log").string() + "\n";
  s += "set -eu\n";
  s += "exec " + shellQuote(fs::absolute(executable).string()) + " sweep " +
       shellQuote(copy.string());
  for (const auto& a : spec.set_arguments) s += " --set " + shellQuote(a);
  for (const auto& a : spec.zip_arguments) s += " --zip " + shellQuote(a);
  for (const auto& a : spec.pivot_arguments) s += " --pivot " + shellQuote(a);
  if (!spec.only.empty()) {
    std::string names;
    for (const auto& n : spec.only) names += (names.empty() ? "" : ",") + n;
    s += " --only " + shellQuote(names);
  }
  s += " --output " + shellQuote(out.string()) + " --jobs " + std::to_string(slurm.jobs) +
       " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(shards) + "\"\n";
  const fs::path script = folder / "sweep.sbatch";
  writeFileAtomically(script, s);
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  return script;
}

std::string submitSlurmScript(const fs::path& script) {
  const std::string command = "sbatch --parsable '" + script.string() + "'";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) throw Error("cannot run sbatch");
  char buffer[256] = {};
  std::string job;
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) job += buffer;
  const int status = ::pclose(pipe);
  if (status != 0) {
    throw Error("sbatch failed (exit status " + std::to_string(status) + ") for " +
                script.string());
  }
  while (!job.empty() && (job.back() == '\n' || job.back() == ' ')) job.pop_back();
  return job;
}

Shard parseShard(const std::string& text) {
  Shard shard;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no /");
    std::size_t used = 0;
    shard.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("trailing");
    shard.count = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw Error("--shard " + text + ": expected I/K (integers, 0 <= I < K)");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw Error("--shard " + text + ": expected I/K with 0 <= I < K; shards count from 0, as " +
                "SLURM_ARRAY_TASK_ID does in the array script (the shards of " +
                std::to_string(std::max(shard.count, 1)) + " are 0/" +
                std::to_string(std::max(shard.count, 1)) + " to " +
                std::to_string(std::max(shard.count, 1) - 1) + "/" +
                std::to_string(std::max(shard.count, 1)) + ")");
  }
  return shard;
}

}  // namespace octane::experiments
