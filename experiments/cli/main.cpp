// The `octane` command-line program: `octane run CONFIG [--output DIR] [--quiet]` runs one
// experiment file and writes its results; `octane sweep CONFIG --jobs N --output DIR` runs it at
// every point of a sweep (`octane sweep merge DIR...` builds the tables); `octane types` lists what
// files may use; `octane replay FILE` re-solves a dumped solver problem; see docs/experiments.md
// and docs/reliability.md. Every command but merge/verify loads the plug-ins the file names
// (`plugins = [...]`) and those given with --plugin PATH (docs/extending.md).

#include <algorithm>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "octane/core/error.hpp"
#include "octane/experiments/batch/slurm.hpp"
#include "octane/experiments/batch/sweep.hpp"
#include "octane/experiments/batch/sweep_merge.hpp"
#include "octane/experiments/batch/sweep_runner.hpp"
#include "octane/experiments/builtin/builtin_types.hpp"
#include "octane/experiments/harness/build_info.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/plugin_loader.hpp"
#include "octane/experiments/harness/progress.hpp"
#include "octane/experiments/records/replay.hpp"
#include "octane/experiments/rover/registry.hpp"

namespace {

namespace ex = octane::experiments;

std::string versionText() {
  const auto& b = ex::buildInfo();
  return "octane " + b.octane_version + " (git " + b.git_revision + ", " + b.build_type + ", " +
         b.compiler + ")";
}

/// The types this program knows: the generic ones, the paper's rover application and those of
/// the plug-ins in `a` then `b` (a file's and the command line's).
ex::ExperimentRegistry programRegistry(const std::vector<std::filesystem::path>& a = {},
                                       const std::vector<std::string>& b = {}) {
  ex::ExperimentRegistry registry = ex::builtinRegistry();
  ex::addRoverTypes(registry);
  ex::loadPlugins(a, registry);
  for (const auto& p : b) ex::loadPlugin(p, registry);
  return registry;
}

/// The plug-in option of run, sweep, types and replay.
void addPluginOption(CLI::App* command, std::vector<std::string>& plugins) {
  command->add_option("--plugin", plugins,
                      "PATH: load a plug-in (a shared library of types, docs/extending.md) "
                      "besides the file's `plugins`; repeatable");
}

struct RunOptions {
  std::string config;
  std::string output;
  std::vector<std::string> sets;
  std::vector<std::string> only;
  std::vector<std::string> plugins;
  bool quiet = false;
  double progress_interval = 60.0;
};

/// `--only NAME,...`: keeps those controllers (in the file's order); an unknown name is an error
/// listing the controllers.
void keepOnly(ex::Experiment& e, const std::vector<std::string>& only) {
  if (only.empty()) return;
  std::vector<std::string> names;
  for (const auto& c : e.controllers) names.push_back(c->name());
  for (const auto& name : only) {
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string list;
      for (const auto& n : names) {
        if (!list.empty()) list += ", ";
        list += n;
      }
      throw octane::Error("--only " + name + ": no controller of that name (controllers: " + list +
                          ")");
    }
  }
  std::erase_if(e.controllers, [&](const auto& c) {
    return std::find(only.begin(), only.end(), c->name()) == only.end();
  });
  if (std::find(only.begin(), only.end(), e.table_baseline) == only.end()) e.table_baseline.clear();
}

int runCommand(const RunOptions& o) {
  const ex::ExperimentRegistry registry = programRegistry(ex::pluginPaths(o.config), o.plugins);
  ex::Experiment experiment = ex::loadExperiment(o.config, o.sets, registry);
  keepOnly(experiment, o.only);
  const std::filesystem::path root = o.output.empty() ? experiment.settings.output : o.output;
  if (!o.quiet) {
    std::cerr << "octane: running '" << experiment.settings.name << "' ("
              << experiment.controllers.size() << " controllers, " << experiment.settings.duration
              << " s at dt = " << experiment.settings.dt << " s)\n";
  }
  ex::ProgressReporter progress(!o.quiet, o.progress_interval);
  ex::installInterruptHandler();
  ex::ExperimentOutput out;
  try {
    out = ex::runExperiment(experiment, root, &progress);
  } catch (const octane::Error& e) {
    if (!ex::interruptRequested()) throw;
    std::cerr << "octane: " << e.what() << "; "
              << (root / experiment.settings.name / "experiment.json").string()
              << " says \"status\": \"incomplete\" (the runs before it are complete)\n";
    return 130;
  }
  std::cout << out.table.markdown();
  if (out.relative)
    std::cout << "\nRelative to " << experiment.table_baseline << ":\n"
              << out.relative->markdown(3);
  std::cout << ex::failureSummary(out);
  if (!o.quiet) {
    std::cout << "\nResults written to " << out.directory.string() << "/:\n";
    for (const auto& f : out.files) std::cout << "  " << f.string() << "\n";
  }
  if (!ex::anyRunFailed(out)) return 0;
  for (const auto& name : ex::runsFailingEverySample(out)) {
    std::cerr << "octane: no sample of '" << name << "' succeeded\n";
  }
  if (ex::anyRunEndedEarly(out)) std::cerr << "octane: a run ended early (see the table's notes)\n";
  return 3;
}

struct SweepOptions {
  std::string config;
  std::string output;
  std::vector<std::string> sets;
  std::vector<std::string> zips;
  std::vector<std::string> pivots;
  std::vector<std::string> only;
  std::vector<std::string> plugins;
  int jobs = 1;
  std::size_t max_points = ex::kMaxSweepPoints;
  std::string shard;
  bool retry_failed = false;
  bool quiet = false;
  double progress_interval = 60.0;
  bool slurm = false;
  bool submit = false;
  ex::SlurmOptions slurm_options;
};

std::filesystem::path selfExecutable() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw octane::Error("cannot find the octane program (/proc/self/exe): " + ec.message());
  return exe;
}

void printCounts(const ex::SweepCounts& c, const std::filesystem::path& dir) {
  std::cout << "sweep: " << c.total << " points, " << c.complete << " complete, " << c.failed
            << " failed, " << c.pending << " pending";
  if (c.damaged > 0) std::cout << ", " << c.damaged << " damaged";
  if (c.ran > 0) std::cout << "; " << c.ran << " ran here";
  std::cout << " (" << dir.string() << "/sweep.json)\n";
  for (const auto& problem : c.problems) std::cout << "  damaged: " << problem << "\n";
  std::cout << "runs: " << c.runs << " controller runs in the complete points, " << c.shared
            << " rows shared from another point's run";
  if (c.ran > 0) std::cout << "; " << c.runs_here << " runs here";
  std::cout << "\n";
}

int slurmCommand(const SweepOptions& o, const ex::SweepSpec& spec, std::size_t points,
                 const std::filesystem::path& output) {
  ex::SlurmOptions slurm = o.slurm_options;
  slurm.jobs = o.jobs;
  const auto script = ex::writeSlurmScript(spec, slurm, output, selfExecutable());
  std::cout << "Slurm job-array script: " << script.string() << " (" << points << " points)\n";
  if (!o.submit) {
    std::cout << "Submit it with:  sbatch " << script.string() << "\n";
    return 0;
  }
  std::cout << "Submitted job " << ex::submitSlurmScript(script) << "\n";
  return 0;
}

int sweepCommand(const SweepOptions& o) {
  ex::SweepSpec spec = ex::loadSweep(o.config, o.sets, o.max_points);
  // Every point's config.toml names the file's and the command line's plug-ins, absolute, so
  // that the workers (and Slurm's tasks) load the same ones; their SHA-256 enter the point ids.
  std::vector<std::filesystem::path> plugins = ex::pluginPaths(spec.base, spec.source);
  for (const auto& p : o.plugins) plugins.push_back(std::filesystem::absolute(p));
  ex::setPluginPaths(spec.base, plugins);
  for (const auto& z : o.zips) ex::addZipAxis(spec, z);
  for (const auto& p : o.pivots) ex::addPivotArgument(spec, p);
  spec.only = o.only;
  const ex::ExperimentRegistry registry = programRegistry(plugins);
  ex::validateSweep(spec, registry);
  const std::vector<ex::SweepPoint> points =
      ex::expandSweep(spec, ex::provenance(ex::buildInfo().git_revision));
  const std::filesystem::path output =
      o.output.empty() ? ex::defaultSweepOutput(spec) : std::filesystem::path(o.output);
  if (o.slurm) return slurmCommand(o, spec, points.size(), output);
  ex::SweepRunOptions run;
  run.output = output;
  run.executable = selfExecutable();
  run.jobs = o.jobs;
  run.retry_failed = o.retry_failed;
  run.quiet = o.quiet;
  run.progress_interval = o.progress_interval;
  if (!o.shard.empty()) {
    const ex::Shard shard = ex::parseShard(o.shard);
    run.shard = shard.index;
    run.shards = shard.count;
  }
  const ex::SweepCounts c = ex::runSweep(spec, points, run);
  printCounts(c, output);
  if (c.interrupted) {
    std::cerr
        << "octane: sweep interrupted; completed points are kept, run the same command to resume\n";
    return 130;
  }
  if (c.merged) {
    std::cout << "Tables: " << (output / "table.md").string() << ", .csv, .tex\n";
  } else {
    std::cout << "Other shards have points pending; `octane sweep merge " << output.string()
              << "` builds the tables when they are done\n";
  }
  for (const auto& run : c.failed_runs) std::cout << "  failed run: " << run << "\n";
  return c.failed > 0 || !c.failed_runs.empty() ? 3 : 0;
}

int mergeCommand(const std::vector<std::string>& dirs, const std::string& output,
                 const std::vector<std::string>& pivot_arguments) {
  std::vector<ex::SweepPivot> pivots;
  for (const auto& p : pivot_arguments) pivots.push_back(ex::parsePivot(p));
  if (output.empty() && dirs.size() > 1) {
    throw octane::Error("sweep merge: several folders need --output DIR (the merged folder)");
  }
  const std::filesystem::path dir = output.empty() ? dirs[0] : output;
  const auto c = output.empty()
                     ? ex::mergeSweep(dir, pivots)
                     : ex::mergeSweeps(std::vector<std::filesystem::path>(dirs.begin(), dirs.end()),
                                       dir, pivots);
  printCounts(c, dir);
  std::cout << "Tables: " << (dir / "table.md").string() << ", .csv, .tex\n";
  return c.pending + c.damaged > 0 ? 4 : 0;
}

int verifyCommand(const std::string& dir) {
  const auto c = ex::verifySweep(dir);
  printCounts(c, dir);
  if (c.damaged == 0) std::cout << "Every complete point matches its file list.\n";
  return c.damaged > 0 ? 5 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"octane: closed-loop optimal-control experiments"};
  app.set_version_flag("--version", versionText());
  app.require_subcommand(1);

  RunOptions r;
  CLI::App* run = app.add_subcommand("run", "Run an experiment file (TOML) and write its results");
  run->add_option("CONFIG", r.config, "Experiment file, e.g. experiments/configs/cartpole_lqr.toml")
      ->required();
  run->add_option("-o,--output", r.output,
                  "Results root (default: [experiment] output); results go to DIR/<name>/");
  run->add_option("--set", r.sets, "KEY=VALUE: override a key of the file (e.g. model.mass=2)");
  run->add_option("--only", r.only, "NAME,...: run only these controllers")->delimiter(',');
  run->add_flag("-q,--quiet", r.quiet, "Print only the comparison table; no progress bar");
  addPluginOption(run, r.plugins);
  run->add_option("--progress-interval", r.progress_interval,
                  "Seconds between progress lines when stderr is not a terminal")
      ->capture_default_str();

  SweepOptions w;
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run an experiment at every point of its [sweep] (and --set KEY=V1,V2,...)");
  sweep->add_option("CONFIG", w.config,
                    "Experiment file with a [sweep] table, or any file with --set");
  sweep->add_option("-o,--output", w.output, "Sweep folder (default: [experiment] output/<name>)");
  sweep->add_option("--set", w.sets,
                    "KEY=V (override) or KEY=V1,V2,... (a sweep axis); repeatable");
  sweep->footer(
      "A point runs only the controllers its parameters change: a controller run the same at "
      "several points is run once, by the first, and shared (table.csv column shared_from). See "
      "docs/experiments.md, \"Shared runs\".");
  sweep->add_option("--zip", w.zips,
                    "KEY1,KEY2,...=V1a:V2a:...,V1b:V2b:...: an axis of keys that move together, "
                    "one value per key separated by ':' for each point; repeatable");
  sweep->add_option("--pivot", w.pivots,
                    "METRIC:ROWS:COLUMNS[@CONTROLLER]: a pivot table of a metric by two swept "
                    "parameters, as [[sweep.pivot]]; repeatable");
  sweep
      ->add_option("--only", w.only,
                   "NAME,...: run only these controllers at every point (their runs are shared "
                   "with the same sweep without --only)")
      ->delimiter(',');
  sweep->add_option("-j,--jobs", w.jobs, "Worker processes (one point per process)")
      ->capture_default_str();
  sweep->add_option("--shard", w.shard,
                    "I/K: run only the points with index % K == I (shards count from 0, as "
                    "SLURM_ARRAY_TASK_ID in the array script: 0/K to K-1/K)");
  sweep->add_option("--max-points", w.max_points, "Allow sweeps of more points than this")
      ->capture_default_str();
  sweep->add_flag("--retry-failed", w.retry_failed, "Run the points recorded as failed again");
  addPluginOption(sweep, w.plugins);
  sweep->add_flag("-q,--quiet", w.quiet, "No progress output");
  sweep
      ->add_option("--progress-interval", w.progress_interval,
                   "Seconds between progress lines when stderr is not a terminal")
      ->capture_default_str();
  sweep->add_flag("--slurm", w.slurm,
                  "Write a Slurm job-array script (DIR/slurm/sweep.sbatch) instead of running");
  sweep->add_flag("--submit", w.submit, "With --slurm: submit the script with sbatch");
  sweep->add_option("--slurm-shards", w.slurm_options.shards,
                    "Array tasks (default: min(points, 100))");
  sweep->add_option("--slurm-parallel", w.slurm_options.parallel,
                    "At most this many tasks at once (%)");
  sweep->add_option("--slurm-time", w.slurm_options.time, "Time limit per task (sbatch --time)");
  sweep->add_option("--slurm-mem", w.slurm_options.memory, "Memory per task (sbatch --mem)");
  sweep->add_option("--slurm-partition", w.slurm_options.partition,
                    "Partition (sbatch --partition)");
  sweep->add_option("--slurm-option", w.slurm_options.extra,
                    "Another #SBATCH line, e.g. --account=abc");
  std::vector<std::string> merge_dirs;
  std::string merge_output;
  CLI::App* merge = sweep->add_subcommand(
      "merge", "Rebuild a sweep folder's manifest and tables (several: merge shards into one)");
  merge->add_option("DIR", merge_dirs, "The sweep's output folder(s)")->required();
  merge->add_option("-o,--output", merge_output,
                    "Merge the folders of separate shards of one sweep into this folder");
  std::vector<std::string> merge_pivots;
  merge->add_option("--pivot", merge_pivots,
                    "METRIC:ROWS:COLUMNS[@CONTROLLER]: add a pivot table (kept in sweep.json)");
  std::string verify_dir;
  CLI::App* verify = sweep->add_subcommand(
      "verify", "Check every point of a sweep folder against its file list; run nothing");
  verify->add_option("DIR", verify_dir, "The sweep's output folder")->required();

  std::string partial;
  std::string final;
  CLI::App* point =
      app.add_subcommand("point", "Run one prepared sweep point (used by `octane sweep`)");
  // Hidden: the worker of `octane sweep`, run by it (docs/extending.md, "Sweep workers"); it
  // loads the plug-ins its point's config.toml names.
  point->group("");
  point->add_option("PARTIAL", partial)->required();
  point->add_option("FINAL", final)->required();

  CLI::App* types =
      app.add_subcommand("types", "List every model, reference and controller type with its keys");
  std::vector<std::string> types_plugins;
  addPluginOption(types, types_plugins);

  std::string replay_file;
  std::string replay_solver;
  CLI::App* replay = app.add_subcommand(
      "replay", "Re-solve a dumped solver problem (RESULTS/<run>/dumps/sample_<k>.json)");
  replay->add_option("FILE", replay_file, "The dump file")->required();
  replay->add_option("--solver", replay_solver,
                     "riccati, sparse-kkt, ipopt or nlopt (default: riccati for a QP dump, the "
                     "controller's own solver for an NLP dump)");
  std::vector<std::string> replay_plugins;
  addPluginOption(replay, replay_plugins);

  try {
    app.parse(argc, argv);
    if (sweep->parsed() && !merge->parsed() && !verify->parsed() && w.config.empty()) {
      throw CLI::RequiredError("CONFIG (or: octane sweep merge DIR, octane sweep verify DIR)");
    }
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a bad argument is a bad input (exit code 1) like a bad file.
    return app.exit(e) == 0 ? 0 : 1;
  }
  try {
    if (run->parsed()) return runCommand(r);
    if (merge->parsed()) return mergeCommand(merge_dirs, merge_output, merge_pivots);
    if (verify->parsed()) return verifyCommand(verify_dir);
    if (sweep->parsed()) return sweepCommand(w);
    if (point->parsed()) {
      const auto plugins = ex::pluginPaths(std::filesystem::path(partial) / "config.toml");
      return ex::runSweepPoint(partial, final, programRegistry(plugins));
    }
    if (types->parsed()) {
      std::cout << programRegistry({}, types_plugins).describe();
      return 0;
    }
    if (replay->parsed()) {
      if (!replay_solver.empty()) ex::parseReplayBackend(replay_solver);  // before the file
      const auto registry = programRegistry(ex::dumpPluginPaths(replay_file), replay_plugins);
      std::cout << ex::replayDumpFile(replay_file, replay_solver, registry);
      return 0;
    }
  } catch (const octane::Error& e) {
    std::cerr << "octane: error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "octane: error: out of memory (the file asks for more than this machine has; "
                 "see the limits in docs/reliability.md)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "octane: unexpected error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
