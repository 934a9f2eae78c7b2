// The `octane` command-line program: `octane run CONFIG [--output DIR] [--quiet]` runs one
// experiment file and writes its results; `octane types` lists what files may use; see
// docs/experiments.md.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "octane/core/error.hpp"
#include "octane/experiments/build_info.hpp"
#include "octane/experiments/experiment.hpp"
#include "octane/experiments/rover_registry.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// A progress bar on stderr for long runs: drawn only when stderr is a terminal, at most ten
/// times a second, and only once a run has taken longer than half a second. Nothing here
/// allocates in onStep(), which runs inside the control loop.
class ProgressBar final : public octane::experiments::RunObserver {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO) == 1) {}

  void onStart(const std::string& controller, int steps) override {
    name_ = controller;
    steps_ = steps;
    start_ = Clock::now();
    last_draw_ = start_;
    drawn_ = false;
  }

  void onStep(int k, int steps) override {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    if (!drawn_ && now - start_ < std::chrono::milliseconds(500)) return;
    last_draw_ = now;
    drawn_ = true;
    draw(k, steps);
  }

  void onFinish(const octane::experiments::RunRecord&) override {
    if (drawn_) {
      draw(steps_, steps_);
      std::fputc('\n', stderr);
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
                std::string (octane::experiments::ExperimentRegistry::*help)(const std::string&) const,
                const octane::experiments::ExperimentRegistry& registry) {
  std::cout << kind << " types:\n";
  for (const auto& type : types) {
    std::cout << "  " << type << "\n";
    std::string text = (registry.*help)(type);
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = text.find('\n', start);
      const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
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

int runCommand(const std::string& config, const std::string& output, bool quiet) {
  namespace ex = octane::experiments;
  const ex::ExperimentRegistry registry = programRegistry();
  ex::Experiment experiment = ex::loadExperiment(config, registry);
  const std::filesystem::path root = output.empty() ? experiment.settings.output : output;
  if (!quiet) {
    std::cerr << "octane: running '" << experiment.settings.name << "' ("
              << experiment.controllers.size() << " controllers, " << experiment.settings.duration
              << " s at dt = " << experiment.settings.dt << " s)\n";
  }
  ProgressBar progress(!quiet);
  const ex::ExperimentOutput out = ex::runExperiment(experiment, root, &progress);
  std::cout << out.table.markdown();
  if (out.relative) std::cout << "\nRelative to " << experiment.table_baseline << ":\n" << out.relative->markdown(3);
  if (!quiet) {
    std::cout << "\nResults written to " << out.directory.string() << "/:\n";
    for (const auto& f : out.files) std::cout << "  " << f.string() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"octane: closed-loop optimal-control experiments"};
  app.set_version_flag("--version", versionText());
  app.require_subcommand(1);

  std::string config;
  std::string output;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Run an experiment file (TOML) and write its results");
  run->add_option("CONFIG", config, "Experiment file, e.g. experiments/configs/cartpole_lqr.toml")
      ->required();
  run->add_option("-o,--output", output,
                  "Results root (default: [experiment] output); results go to DIR/<name>/");
  run->add_flag("-q,--quiet", quiet, "Print only the comparison table; no progress bar");

  CLI::App* types =
      app.add_subcommand("types", "List every model, reference and controller type with its keys");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (run->parsed()) return runCommand(config, output, quiet);
    if (types->parsed()) return typesCommand();
  } catch (const octane::Error& e) {
    std::cerr << "octane: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "octane: unexpected error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
