// The `octane` command-line program: `octane run CONFIG [--output DIR] [--quiet]` runs one
// experiment file and writes its results; `octane sweep CONFIG --jobs N --output DIR` runs it at
// every point of a sweep (`octane sweep merge DIR` builds the tables); `octane types` lists what
// files may use; `octane replay FILE` re-solves a dumped solver problem; see docs/experiments.md
// and docs/reliability.md.

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "octane/core/error.hpp"
#include "octane/experiments/build_info.hpp"
#include "octane/experiments/experiment.hpp"
#include "octane/experiments/replay.hpp"
#include "octane/experiments/rover/registry.hpp"
#include "octane/experiments/sweep.hpp"
#include "octane/experiments/sweep_runner.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// Set by SIGINT/SIGTERM during `octane run`; the next control step stops the run.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onRunInterrupt(int) { g_interrupted = 1; }

/// Progress of long runs on stderr: a bar when stderr is a terminal (at most ten times a second,
/// once a run has taken longer than half a second), otherwise one line every `interval` seconds
/// (a Slurm or CI log). Nothing here allocates in onStep(), which runs inside the control loop.
class ProgressBar final : public octane::experiments::RunObserver {
 public:
  ProgressBar(bool enabled, double interval)
      : enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1), interval_(interval) {}

  void onStart(const std::string& controller, int steps) override {
    name_ = controller;
    steps_ = steps;
    start_ = Clock::now();
    last_draw_ = start_;
    drawn_ = false;
  }

  void onStep(int k, int steps) override {
    if (g_interrupted) {
      if (drawn_) std::fputc('\n', stderr);
      throw octane::Error("interrupted at step " + std::to_string(k) + " of " +
                          std::to_string(steps) + " of '" + name_ + "'");
    }
    if (!enabled_) return;
    const auto now = Clock::now();
    if (!tty_) {
      if (now - last_draw_ < std::chrono::duration<double>(interval_)) return;
      last_draw_ = now;
      const double elapsed = std::chrono::duration<double>(now - start_).count();
      const double eta = k > 0 ? elapsed / k * (steps - k) : 0.0;
      std::fprintf(stderr, "octane: %s: step %d/%d (%d%%), %.0f s elapsed, about %.0f s to go\n",
                   name_.c_str(), k, steps, steps > 0 ? 100 * k / steps : 100, elapsed, eta);
      std::fflush(stderr);
      return;
    }
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    if (!drawn_ && now - start_ < std::chrono::milliseconds(500)) return;
    last_draw_ = now;
    drawn_ = true;
    draw(k, steps);
  }

  void onFinish(const octane::experiments::RunRecord& record) override {
    if (drawn_) {
      draw(record.steps(), steps_);
      std::fputc('\n', stderr);
    }
    // A run cut short by its plant is recorded as such; say so even with --quiet.
    if (record.end != octane::experiments::RunEnd::Completed) {
      std::fprintf(stderr, "octane: warning: %s\n", record.end_message.c_str());
    }
  }

 private:
  void draw(int k, int steps) const {
    constexpr int kWidth = 30;
    const int filled = steps > 0 ? static_cast<int>(static_cast<long>(kWidth) * k / steps) : kWidth;
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    std::fprintf(stderr, "\r%s [%s] %3d%% %.1f s", name_.c_str(), bar,
                 steps > 0 ? 100 * k / steps : 100, elapsed);
    std::fflush(stderr);
  }

  bool enabled_;
  bool tty_;
  double interval_;
  std::string name_;
  int steps_ = 0;
  Clock::time_point start_;
  Clock::time_point last_draw_;
  bool drawn_ = false;
};

std::string versionText() {
  const auto& b = octane::experiments::buildInfo();
  return "octane " + b.octane_version + " (git " + b.git_revision + ", " + b.build_type + ", " +
         b.compiler + ")";
}

/// The types this program knows: the generic ones and the paper's rover application.
octane::experiments::ExperimentRegistry programRegistry() {
  auto registry = octane::experiments::ExperimentRegistry::withBuiltins();
  octane::experiments::addRoverTypes(registry);
  return registry;
}

void printTypes(const char* kind, const std::vector<std::string>& types,
                std::string (octane::experiments::ExperimentRegistry::*help)(const std::string&)
                    const,
                const octane::experiments::ExperimentRegistry& registry) {
  std::cout << kind << " types:\n";
  for (const auto& type : types) {
    std::cout << "  " << type << "\n";
    std::string text = (registry.*help)(type);
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = text.find('\n', start);
      const std::string line =
          text.substr(start, end == std::string::npos ? std::string::npos : end - start);
      std::cout << "      " << line << "\n";
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  std::cout << "\n";
}

int typesCommand() {
  const auto registry = programRegistry();
  printTypes("model ([model] type)", registry.modelTypes(),
             &octane::experiments::ExperimentRegistry::modelHelp, registry);
  printTypes("reference ([reference] type)", registry.referenceTypes(),
             &octane::experiments::ExperimentRegistry::referenceHelp, registry);
  printTypes("controller ([[controllers]] type)", registry.controllerTypes(),
             &octane::experiments::ExperimentRegistry::controllerHelp, registry);
  return 0;
}

/// The experiment file with single-value --set overrides applied.
octane::experiments::Experiment loadWithOverrides(
    const std::string& config, const std::vector<std::string>& sets,
    const octane::experiments::ExperimentRegistry& registry) {
  namespace ex = octane::experiments;
  if (sets.empty()) return ex::loadExperiment(config, registry);
  ex::TomlValue root = ex::parseTomlFile(config);
  if (root.is_table() && root.as_table().count("sweep") > 0)
    return ex::loadExperiment(config, registry);
  for (const auto& argument : sets) {
    const auto eq = argument.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw octane::Error("--set " + argument + ": expected KEY=VALUE");
    }
    const auto items = ex::splitCommandLineList(argument.substr(eq + 1));
    if (items.size() != 1) {
      throw octane::Error("--set " + argument +
                          ": several values make a sweep; run it with `octane sweep`");
    }
    try {
      ex::setConfigValue(root, argument.substr(0, eq), ex::parseCommandLineValue(items[0]));
    } catch (const octane::Error& e) {
      throw octane::Error("--set " + argument + ": " + e.what());
    }
  }
  return ex::loadExperiment(root, config, registry);
}

struct RunOptions {
  std::string config;
  std::string output;
  std::vector<std::string> sets;
  bool quiet = false;
  double progress_interval = 60.0;
};

/// Per run with samples that did not succeed: how many, and the first one's detail (by
/// constraint name when the controller gives one).
void printFailures(const octane::experiments::ExperimentOutput& out) {
  for (const auto& record : out.records) {
    int failed = 0;
    int first = -1;
    for (std::size_t k = 0; k < record.stats.size(); ++k) {
      if (record.stats[k].status == octane::SolveStatus::Success) continue;
      if (failed++ == 0) first = static_cast<int>(k);
    }
    if (failed == 0) continue;
    const auto& s = record.stats[static_cast<std::size_t>(first)];
    std::cout << "\n"
              << record.controller << ": " << failed << " of " << record.stats.size()
              << " samples did not succeed; the first at t = " << record.t[first]
              << " s: " << octane::toString(s.status);
    if (!s.detailText().empty()) std::cout << " (" << s.detailText() << ")";
    std::cout << "\n";
  }
}

int replayCommand(const std::string& file, const std::string& solver) {
  namespace ex = octane::experiments;
  // An empty --solver: riccati for a QP, the controller's own solver for an NLP.
  std::optional<ex::ReplayBackend> backend;
  if (!solver.empty()) backend = ex::parseReplayBackend(solver);
  std::string format;
  const nlohmann::json doc = ex::readDumpDocument(file, format);
  if (format == ex::kNlpDumpFormat) {
    const ex::NlpDump dump = ex::readNlpDump(doc, file);
    const ex::NlpReplayReport report =
        ex::replayNlp(dump, programRegistry(), backend ? &*backend : nullptr);
    std::cout << report.text(dump);
    return 0;
  }
  const ex::QpDump dump = ex::readQpDump(doc, file);
  const ex::ReplayReport report = ex::replayQp(dump, backend.value_or(ex::ReplayBackend::Riccati));
  std::cout << report.text(dump);
  return 0;
}

int runCommand(const RunOptions& o) {
  namespace ex = octane::experiments;
  const ex::ExperimentRegistry registry = programRegistry();
  ex::Experiment experiment = loadWithOverrides(o.config, o.sets, registry);
  const std::filesystem::path root = o.output.empty() ? experiment.settings.output : o.output;
  if (!o.quiet) {
    std::cerr << "octane: running '" << experiment.settings.name << "' ("
              << experiment.controllers.size() << " controllers, " << experiment.settings.duration
              << " s at dt = " << experiment.settings.dt << " s)\n";
  }
  ProgressBar progress(!o.quiet, o.progress_interval);
  std::signal(SIGINT, onRunInterrupt);
  std::signal(SIGTERM, onRunInterrupt);
  ex::ExperimentOutput out;
  try {
    out = ex::runExperiment(experiment, root, &progress);
  } catch (const octane::Error& e) {
    if (!g_interrupted) throw;
    std::cerr << "octane: " << e.what() << "; "
              << (root / experiment.settings.name / "experiment.json").string()
              << " says \"status\": \"incomplete\" (the runs before it are complete)\n";
    return 130;
  }
  std::cout << out.table.markdown();
  if (out.relative)
    std::cout << "\nRelative to " << experiment.table_baseline << ":\n"
              << out.relative->markdown(3);
  printFailures(out);
  if (!o.quiet) {
    std::cout << "\nResults written to " << out.directory.string() << "/:\n";
    for (const auto& f : out.files) std::cout << "  " << f.string() << "\n";
  }
  return 0;
}

struct SweepOptions {
  std::string config;
  std::string output;
  std::vector<std::string> sets;
  int jobs = 1;
  std::string shard;
  bool retry_failed = false;
  bool quiet = false;
  double progress_interval = 60.0;
  bool slurm = false;
  bool submit = false;
  octane::experiments::SlurmOptions slurm_options;
};

std::filesystem::path selfExecutable() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw octane::Error("cannot find the octane program (/proc/self/exe): " + ec.message());
  return exe;
}

void printCounts(const octane::experiments::SweepCounts& c, const std::filesystem::path& dir) {
  std::cout << "sweep: " << c.total << " points, " << c.complete << " complete, " << c.failed
            << " failed, " << c.pending << " pending (" << dir.string() << "/sweep.json)\n";
}

int sweepCommand(const SweepOptions& o) {
  namespace ex = octane::experiments;
  const ex::ExperimentRegistry registry = programRegistry();
  const ex::SweepSpec spec = ex::loadSweep(o.config, o.sets);
  ex::validateSweep(spec, registry);
  const std::vector<ex::SweepPoint> points = ex::expandSweep(spec, ex::buildInfo().git_revision);
  std::filesystem::path output = o.output;
  if (output.empty()) {
    // [experiment] output / name, as `octane run` would write.
    const nlohmann::json j = ex::tomlToJson(spec.base);
    const auto& e = j.at("experiment");
    output = std::filesystem::path(e.value("output", "results")) / e.value("name", "sweep");
  }
  if (o.slurm) {
    ex::SlurmOptions slurm = o.slurm_options;
    slurm.jobs = o.jobs;
    const auto script = ex::writeSlurmScript(spec, slurm, output, selfExecutable());
    std::cout << "Slurm job-array script: " << script.string() << " (" << points.size()
              << " points)\n";
    if (!o.submit) {
      std::cout << "Submit it with:  sbatch " << script.string() << "\n";
      return 0;
    }
    const std::string command = "sbatch --parsable '" + script.string() + "'";
    std::FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr) throw octane::Error("cannot run sbatch");
    char buffer[256] = {};
    std::string job;
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) job += buffer;
    const int status = ::pclose(pipe);
    if (status != 0)
      throw octane::Error("sbatch failed (exit status " + std::to_string(status) + ") for " +
                          script.string());
    while (!job.empty() && (job.back() == '\n' || job.back() == ' ')) job.pop_back();
    std::cout << "Submitted job " << job << "\n";
    return 0;
  }
  ex::SweepRunOptions run;
  run.output = output;
  run.executable = selfExecutable();
  run.jobs = o.jobs;
  run.retry_failed = o.retry_failed;
  run.quiet = o.quiet;
  run.progress_interval = o.progress_interval;
  if (!o.shard.empty()) {
    const auto slash = o.shard.find('/');
    try {
      if (slash == std::string::npos) throw std::invalid_argument("no /");
      std::size_t used = 0;
      run.shard = std::stoi(o.shard.substr(0, slash), &used);
      if (used != slash) throw std::invalid_argument("trailing");
      run.shards = std::stoi(o.shard.substr(slash + 1), &used);
      if (used != o.shard.size() - slash - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw octane::Error("--shard " + o.shard + ": expected I/K (integers, 0 <= I < K)");
    }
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
  return c.failed > 0 ? 3 : 0;
}

int mergeCommand(const std::string& dir) {
  const auto c = octane::experiments::mergeSweep(dir);
  printCounts(c, dir);
  std::cout << "Tables: " << (std::filesystem::path(dir) / "table.md").string() << ", .csv, .tex\n";
  return c.pending > 0 ? 4 : 0;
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
  run->add_flag("-q,--quiet", r.quiet, "Print only the comparison table; no progress bar");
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
  sweep->add_option("-j,--jobs", w.jobs, "Worker processes (one point per process)")
      ->capture_default_str();
  sweep->add_option("--shard", w.shard, "I/K: run only the points with index % K == I");
  sweep->add_flag("--retry-failed", w.retry_failed, "Run the points recorded as failed again");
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
  std::string merge_dir;
  CLI::App* merge = sweep->add_subcommand("merge", "Rebuild a sweep folder's manifest and tables");
  merge->add_option("DIR", merge_dir, "The sweep's output folder")->required();

  std::string partial;
  std::string final;
  CLI::App* point =
      app.add_subcommand("point", "Run one prepared sweep point (used by `octane sweep`)");
  point->group("");  // hidden: the worker of `octane sweep`
  point->add_option("PARTIAL", partial)->required();
  point->add_option("FINAL", final)->required();

  CLI::App* types =
      app.add_subcommand("types", "List every model, reference and controller type with its keys");

  std::string replay_file;
  std::string replay_solver;
  CLI::App* replay = app.add_subcommand(
      "replay", "Re-solve a dumped solver problem (RESULTS/<run>/dumps/sample_<k>.json)");
  replay->add_option("FILE", replay_file, "The dump file")->required();
  replay->add_option("--solver", replay_solver,
                     "riccati, sparse-kkt, ipopt or nlopt (default: riccati for a QP dump, the "
                     "controller's own solver for an NLP dump)");

  try {
    app.parse(argc, argv);
    if (sweep->parsed() && !merge->parsed() && w.config.empty()) {
      throw CLI::RequiredError("CONFIG (or: octane sweep merge DIR)");
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (run->parsed()) return runCommand(r);
    if (merge->parsed()) return mergeCommand(merge_dir);
    if (sweep->parsed()) return sweepCommand(w);
    if (point->parsed())
      return octane::experiments::runSweepPoint(partial, final, programRegistry());
    if (types->parsed()) return typesCommand();
    if (replay->parsed()) return replayCommand(replay_file, replay_solver);
  } catch (const octane::Error& e) {
    std::cerr << "octane: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "octane: unexpected error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
