// Sweeps through the `octane` program (experiments/harness/sweep_runner): throughput of a
// CPU-bound sweep on 1 and 2 worker processes, resuming a completed sweep (nothing to do) and
// merging its points into the tables, as functions of the number of points.
//
//   build/benchmarks/sweep_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// Each iteration runs the program as a child process (as a user does); the times are wall clock.

#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("octane_sweep_benchmark_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void octane(const std::string& arguments) {
  const std::string command = std::string("'") + OCTANE_CLI + "' " + arguments + " >/dev/null 2>&1";
  const int status = std::system(command.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("failed: " + command);
}

/// A double-integrator LQR sweep over `points` masses; `duration` sets the work per point.
fs::path sweepFile(int points, double duration) {
  const fs::path file =
      scratch() / ("sweep_" + std::to_string(points) + "_" + std::to_string(duration) + ".toml");
  std::ofstream out(file);
  out << "[experiment]\nname = \"bench\"\nduration = " << duration
      << "\ndt = 0.002\nx0 = [1.0, 0.0]\n"
      << "[model]\ntype = \"double_integrator\"\n"
      << "[[controllers]]\ntype = \"lqr\"\nname = \"LQR\"\n[controllers.weights]\nq = [1.0, "
         "0.1]\nr = [1.0]\n"
      << "[sweep]\n[[sweep.grid]]\nkey = \"model.mass\"\nvalues = [";
  for (int i = 0; i < points; ++i) out << (i ? ", " : "") << 1.0 + 0.001 * i;
  out << "]\n";
  return file;
}

/// A completed sweep of `points` points (run once per size, on two workers).
fs::path completedSweep(int points) {
  static std::map<int, fs::path> done;
  auto it = done.find(points);
  if (it != done.end()) return it->second;
  const fs::path dir = scratch() / ("done_" + std::to_string(points));
  octane("sweep '" + sweepFile(points, 0.01).string() + "' --jobs 2 -q -o '" + dir.string() + "'");
  return done[points] = dir;
}

/// Throughput: 8 CPU-bound points (about 0.6 s each) on `jobs` workers, from scratch.
void BM_SweepThroughput(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const double duration = static_cast<double>(state.range(1));
  const fs::path file = sweepFile(8, duration);
  int run = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const fs::path dir =
        scratch() / ("throughput_" + std::to_string(jobs) + "_" + std::to_string(run++));
    fs::remove_all(dir);
    state.ResumeTiming();
    octane("sweep '" + file.string() + "' --jobs " + std::to_string(jobs) + " -q -o '" +
           dir.string() + "'");
    state.PauseTiming();
    fs::remove_all(dir);
    state.ResumeTiming();
  }
  state.counters["points_per_s"] = benchmark::Counter(8.0 * static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SweepThroughput)
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({1, 60})
    ->Args({2, 60})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

/// Resume of a completed sweep: expand, validate, find every point complete, rewrite the
/// manifest and the tables.
void BM_SweepResume(benchmark::State& state) {
  const int points = static_cast<int>(state.range(0));
  const fs::path dir = completedSweep(points);
  const std::string command =
      "sweep '" + sweepFile(points, 0.01).string() + "' -q -o '" + dir.string() + "'";
  for (auto _ : state) octane(command);
}
BENCHMARK(BM_SweepResume)->Arg(10)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

/// `octane sweep merge DIR`: the manifest and every table from the point folders.
void BM_SweepMerge(benchmark::State& state) {
  const int points = static_cast<int>(state.range(0));
  const fs::path dir = completedSweep(points);
  for (auto _ : state) octane("sweep merge '" + dir.string() + "'");
}
BENCHMARK(BM_SweepMerge)->Arg(10)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(scratch(), ec);
  return 0;
}
