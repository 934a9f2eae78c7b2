#include "octane/experiments/batch/sweep_runner.hpp"
#include "octane/experiments/batch/sweep_merge.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "octane/experiments/harness/build_info.hpp"
#include "octane/experiments/harness/comparison_table.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/metrics.hpp"
#include "octane/experiments/harness/plugin_loader.hpp"
#include "octane/experiments/harness/files.hpp"
#include "octane/experiments/harness/recorder.hpp"
#include "sweep_folder.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using sweep_folder::Check;
using sweep_folder::checkWritableFolder;
using sweep_folder::Json;
using sweep_folder::manifest;
using sweep_folder::PointState;
using sweep_folder::readJson;
using sweep_folder::scanPoint;
using sweep_folder::writeJsonAtomically;

namespace {

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  }
  return buffer;
}

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onSweepInterrupt(int) { g_interrupted = 1; }

/// Header and point list of a sweep, as sweep.json stores them.
Json sweepHeader(const SweepSpec& spec, const std::vector<SweepPoint>& points) {
  Json h = Json::object();
  h["format"] = "octane-sweep-1";
  h["experiment"] = points.empty() ? ""
                                   : tomlToJson(points[0].config)
                                         .value("experiment", nlohmann::json::object())
                                         .value("name", "");
  h["config_file"] = spec.source.string();
  h["set"] = spec.set_arguments;
  h["zip"] = spec.zip_arguments;
  h["only"] = spec.only;
  h["revision"] = buildInfo().git_revision;
  h["plugins"] = pluginsJson();  // name, path and SHA-256 of the plug-ins behind the points
  h["parameters"] = spec.parameters();
  h["repetition"] = spec.repetitions > 1 ? Json(kRepetitionKey) : Json(nullptr);
  h["repetitions"] = spec.repetitions;
  Json pivots = Json::array();
  for (const auto& p : spec.pivots) {
    pivots.push_back({{"metric", p.metric},
                      {"rows", p.rows},
                      {"columns", p.columns},
                      {"controller", p.controller}});
  }
  h["pivots"] = pivots;
  return h;
}

/// The points as sweep.json lists them; `runs` says which point owns each controller's run (the
/// first in sweep order with it), `sweep_id` the id without --only (what makes it the same sweep).
Json pointList(const std::vector<SweepPoint>& points) {
  Json list = Json::array();
  for (const auto& p : points) {
    Json runs = Json::array();
    for (const auto& r : p.runs) {
      runs.push_back({{"controller", r.controller}, {"run", r.id}, {"from", points[r.owner].id}});
    }
    list.push_back({{"index", p.index},
                    {"id", p.id},
                    {"sweep_id", p.sweep_id},
                    {"parameters", p.parameters},
                    {"runs", runs}});
  }
  return list;
}

/// Draws a bar on a terminal, or writes one line every `interval` seconds otherwise.
class SweepProgress {
 public:
  SweepProgress(std::string name, std::size_t total, std::size_t done_before, bool quiet,
                double interval)
      : name_(std::move(name)),
        total_(total),
        done_(done_before),
        enabled_(!quiet),
        tty_(::isatty(STDERR_FILENO) == 1),
        interval_(interval),
        start_(Clock::now()),
        last_(start_) {}

  void update(std::size_t complete, std::size_t failed, std::size_t running, std::size_t ran,
              std::size_t remaining, bool force = false) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (!force && since < (tty_ ? 0.2 : interval_)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta =
        ran > 0 ? elapsed / static_cast<double>(ran) * static_cast<double>(remaining) : NAN;
    char text[256];
    std::snprintf(text, sizeof text, "%zu/%zu points, %zu failed, %zu running, %s elapsed, ETA %s",
                  complete + failed, total_, failed, running, duration(elapsed).c_str(),
                  remaining == 0 ? "0s" : duration(eta).c_str());
    if (tty_) {
      constexpr int kWidth = 24;
      const int filled =
          total_ > 0 ? static_cast<int>(kWidth * (complete + failed) / total_) : kWidth;
      std::string bar(static_cast<std::size_t>(kWidth), '.');
      for (int i = 0; i < filled; ++i) bar[static_cast<std::size_t>(i)] = '#';
      std::fprintf(stderr, "\r%s [%s] %s   ", name_.c_str(), bar.c_str(), text);
      drawn_ = true;
    } else {
      // One line per interval, as documented, even when it reads like the last one (a long point:
      // the elapsed time is printed in whole seconds); only the final report is dropped when it
      // repeats the last line.
      if (force && text == last_text_) return;
      last_text_ = text;
      std::fprintf(stderr, "octane: sweep '%s': %s\n", name_.c_str(), text);
    }
    std::fflush(stderr);
  }
  void finish() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  std::string name_;
  std::size_t total_;
  std::size_t done_;
  bool enabled_;
  bool tty_;
  double interval_;
  Clock::time_point start_;
  Clock::time_point last_;
  bool drawn_ = false;
  std::string last_text_;
};

/// The last lines of a worker's output: the error message it printed.
std::string failureMessage(const std::string& log) {
  std::vector<std::string> lines;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  std::string out;
  const std::size_t from = lines.size() > 5 ? lines.size() - 5 : 0;
  for (std::size_t i = from; i < lines.size(); ++i) out += (out.empty() ? "" : "\n") + lines[i];
  return out;
}

/// A different sweep in the same folder would mix tables: refuse it.
void refuseOtherSweep(const fs::path& dir, const std::vector<SweepPoint>& points) {
  if (fs::exists(dir / "sweep.json")) {
    const Json old = readJson(dir / "sweep.json");
    const Json& old_points = old.contains("points") ? old["points"] : Json::array();
    // The same sweep with another --only is the same sweep: its runs are shared.
    bool same = old_points.size() == points.size();
    for (std::size_t i = 0; same && i < points.size(); ++i) {
      const std::string old_id = old_points[i].value("id", "");
      same = old_points[i].value("sweep_id", old_id) == points[i].sweep_id;
    }
    if (!same) {
      throw Error("--output " + dir.string() +
                  ": holds a different sweep (its sweep.json lists other "
                  "points: another file, other --set values, another build of octane or of a "
                  "plug-in); choose another folder");
    }
  }
}

/// The points of this shard still to run (pending and damaged ones; failed ones too with
/// retry_failed), in order.
std::vector<std::size_t> pointsToRun(const std::vector<PointState>& states,
                                     const SweepRunOptions& options) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(options.shards)) != options.shard) continue;
    if (states[i].status == "complete") continue;
    if (states[i].status == "failed" && !options.retry_failed) continue;
    todo.push_back(i);
  }
  return todo;
}

/// Removes what an earlier owner of a claimed point left: its partial folders (any host, any
/// process: the claim says the point is this process's now) and, for a damaged point, the damaged
/// folder, renamed away first so that no reader sees it half-removed.
void clearForRun(const fs::path& dir, const std::string& id, const std::string& tag) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir / "points", ec)) {
    const std::string f = entry.path().filename().string();
    if (f.rfind(".partial-" + id + "-", 0) == 0) fs::remove_all(entry.path(), ec);
  }
  const fs::path folder = dir / "points" / id;
  if (fs::exists(folder, ec)) {
    const fs::path aside = dir / "points" / (".damaged-" + id + "-" + tag);
    fs::rename(folder, aside, ec);
    fs::remove_all(aside, ec);
  }
}

/// Forks a worker running `octane point PARTIAL FINAL` with its output in PARTIAL/log.txt.
pid_t startWorker(const std::string& exe, const fs::path& partial, const fs::path& final_dir,
                  pid_t self) {
  const std::string log = (partial / "log.txt").string();
  const std::string partial_s = partial.string();
  const std::string final_s = final_dir.string();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("cannot start a worker process: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    // The worker dies with the sweep (SIGKILL included), so nothing runs unobserved.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != self) ::_exit(1);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    const char* argv[] = {exe.c_str(), "point", partial_s.c_str(), final_s.c_str(), nullptr};
    ::execv(exe.c_str(), const_cast<char* const*>(argv));
    std::fprintf(stderr, "octane: error: cannot run %s: %s\n", exe.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

/// Records a point whose worker failed in failed/<id>.{json,log}; returns its message.
std::string recordFailure(const fs::path& dir, const SweepPoint& p, int status, double seconds,
                          const fs::path& partial) {
  const std::string log = readTextFile(partial / "log.txt");
  std::string exit;
  if (WIFSIGNALED(status)) {
    exit = "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  } else {
    exit = "exit code " + std::to_string(WEXITSTATUS(status));
  }
  std::string message = failureMessage(log);
  if (message.empty()) message = exit;
  Json f = {{"index", p.index},
            {"id", p.id},
            {"parameters", p.parameters},
            {"status", "failed"},
            {"exit", exit},
            {"message", message},
            {"seconds", seconds},
            {"finished", utcTimestamp()},
            {"log", "failed/" + p.id + ".log"}};
  writeFileAtomically(dir / "failed" / (p.id + ".log"), log);
  writeJsonAtomically(dir / "failed" / (p.id + ".json"), f);
  return message;
}

/// One call of runSweep: the sweep folder's state, the worker processes of this shard's points
/// and the progress, in named steps.
class SweepRun {
 public:
  SweepRun(const SweepSpec& spec, const std::vector<SweepPoint>& points,
           const SweepRunOptions& options)
      : points_(points),
        options_(options),
        dir_(options.output),
        header_(sweepHeader(spec, points)),
        list_(pointList(points)),
        name_(header_["experiment"].get<std::string>()),
        host_(fileSafeHostName()),
        self_(::getpid()),
        exe_(options.executable.string()) {}

  SweepCounts run() {
    prepare();
    SweepProgress progress(name_, points_.size(), counts_.complete + counts_.failed, options_.quiet,
                           options_.progress_interval);
    progress_ = &progress;
    announce();
    g_interrupted = 0;
    struct sigaction action {};
    action.sa_handler = onSweepInterrupt;
    sigemptyset(&action.sa_mask);
    struct sigaction old_int {};
    struct sigaction old_term {};
    sigaction(SIGINT, &action, &old_int);
    sigaction(SIGTERM, &action, &old_term);
    superviseWorkers();
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    counts_.interrupted = g_interrupted != 0;
    recount();
    progress.update(counts_.complete, counts_.failed, 0, counts_.ran, todo_.size() - counts_.ran,
                    true);
    progress.finish();
    progress_ = nullptr;
    writeManifest(true);
    if (!counts_.interrupted) mergeWhenNothingIsPending();
    return counts_;
  }

 private:
  static constexpr auto kLookAgain = std::chrono::milliseconds(500);

  struct Running {
    std::size_t point;
    fs::path partial;
    Clock::time_point start;
  };

  /// The folder checked and scanned, this shard's points chosen, left-overs removed.
  void prepare() {
    checkWritableFolder(dir_);
    fs::create_directories(dir_ / "points");
    fs::create_directories(dir_ / "failed");
    refuseOtherSweep(dir_, points_);
    states_.reserve(points_.size());
    for (const auto& p : points_) {
      states_.push_back(scanPoint(dir_, p.id));
      ids_.push_back(p.id);
    }
    indexRuns();
    // A point sharing a run from a point outside this sweep that is no longer complete runs again.
    const std::vector<PointState> resolved = effective();
    for (std::size_t i = 0; i < states_.size(); ++i) {
      if (resolved[i].own != states_[i].own) states_[i] = resolved[i];
    }
    todo_ = pointsToRun(states_, options_);
    counts_.total = points_.size();
    writeManifest(true);
  }

  void announce() const {
    if (options_.quiet) return;
    const std::string shard = options_.shards > 1 ? " (shard " + std::to_string(options_.shard) +
                                                        "/" + std::to_string(options_.shards) + ")"
                                                  : "";
    std::fprintf(
        stderr,
        "octane: sweep '%s': %zu points (%zu complete, %zu failed), running %zu on %d worker%s%s\n",
        name_.c_str(), points_.size(), counts_.complete, counts_.failed, todo_.size(),
        options_.jobs, options_.jobs == 1 ? "" : "s", shard.c_str());
  }

  /// The points' states with their shared runs looked at (states_ holds their own folders').
  std::vector<PointState> effective() {
    std::vector<PointState> s = states_;
    sweep_folder::resolveShared(
        ids_, s, [this](const std::string& id) -> const PointState& { return outsideState(id); });
    return s;
  }

  /// A point outside this sweep (an earlier sweep of the file with other --only) that runs are
  /// shared from; scanned once.
  const PointState& outsideState(const std::string& id) {
    auto it = outside_.find(id);
    if (it == outside_.end()) it = outside_.emplace(id, scanPoint(dir_, id, Check::Contents)).first;
    return it->second;
  }

  /// Which point holds each run already: this sweep's complete points, then the complete points
  /// of the folder outside it, so that a run is never done twice in one folder.
  void indexRuns() {
    std::set<std::string> ours(ids_.begin(), ids_.end());
    auto add = [&](const std::string& id, const PointState& s) {
      if (s.own != "complete") return;
      for (const auto& r : s.record["runs"]) {
        if (r.value("from", "") == id) holders_.emplace(r.value("run", ""), id);
      }
    };
    for (std::size_t i = 0; i < ids_.size(); ++i) add(ids_[i], states_[i]);
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir_ / "points", ec)) {
      const std::string name = entry.path().filename().string();
      if (name.size() != 16 || name.find_first_not_of("0123456789abcdef") != std::string::npos ||
          ours.count(name) > 0) {
        continue;
      }
      add(name, outsideState(name));
    }
  }

  /// The counts while points run: of the points' own folders (cheap; shared runs are resolved
  /// by writeManifest).
  void recount() { count(states_); }

  void count(const std::vector<PointState>& states) {
    counts_.complete = counts_.failed = counts_.damaged = 0;
    for (const auto& s : states) {
      counts_.complete += s.status == "complete";
      counts_.failed += s.status == "failed";
      counts_.damaged += s.status == "damaged";
    }
    counts_.pending = counts_.total - counts_.complete - counts_.failed - counts_.damaged;
  }

  /// sweep.json with the shared runs resolved; `final`: the counts too.
  void writeManifest(bool final = false) {
    const std::vector<PointState> states = effective();
    const Json m = manifest(header_, list_, states);
    writeJsonAtomically(dir_ / "sweep.json", m);
    if (!final) return;
    count(states);
    counts_.runs = m["counts"]["runs"].get<std::size_t>();
    counts_.shared = m["counts"]["shared"].get<std::size_t>();
  }

  /// Point i's folder is prepared aside (config.toml, a draft point.json) for its worker.
  /// Claims point i and starts it; false when another process holds it or has completed it.
  bool launch(std::size_t i) {
    const SweepPoint& p = points_[i];
    if (!sweep_folder::claimPoint(dir_, p.id, host_, self_)) return false;
    // Under the claim: complete meanwhile (another process), or ours to (re-)run.
    states_[i] = scanPoint(dir_, p.id, Check::Contents);
    if (states_[i].status == "complete" ||
        (states_[i].status == "failed" && !options_.retry_failed)) {
      sweep_folder::releasePoint(dir_, p.id);
      return false;
    }
    clearForRun(dir_, p.id, host_ + "-" + std::to_string(self_));
    const fs::path partial =
        dir_ / "points" / (".partial-" + p.id + "-" + host_ + "-" + std::to_string(self_));
    std::error_code ec;
    fs::remove_all(partial, ec);
    fs::create_directories(partial);
    writeTextFile(partial / "config.toml", formatToml(p.config));
    Json draft = {{"index", p.index},
                  {"id", p.id},
                  {"parameters", p.parameters},
                  {"repetition", p.repetition},
                  {"revision", header_["revision"]},
                  {"runs", runsOf(i)},
                  {"plugins", header_["plugins"]}};
    writeTextFile(partial / "point.json", draft.dump(2) + "\n");
    const pid_t pid = startWorker(exe_, partial, dir_ / "points" / p.id, self_);
    running_[pid] = Running{i, partial, Clock::now()};
    return true;
  }

  /// Where point i's controllers' runs are to come from: the point that holds the run already,
  /// else the first point of the sweep with it (the point itself: it runs it), unless that point
  /// failed.
  Json runsOf(std::size_t i) const {
    const SweepPoint& p = points_[i];
    Json runs = Json::array();
    for (const auto& r : p.runs) {
      std::string from = points_[r.owner].id;
      const auto held = holders_.find(r.id);
      if (held != holders_.end()) {
        from = held->second;
      } else if (r.owner != i && states_[r.owner].own == "failed" && !options_.retry_failed) {
        from = p.id;
      }
      runs.push_back({{"controller", r.controller}, {"run", r.id}, {"from", from}});
    }
    return runs;
  }

  /// A worker ended: its point is complete, interrupted (it stays pending) or failed (recorded).
  void finished(pid_t pid, int status) {
    const Running r = running_.at(pid);
    running_.erase(pid);
    const SweepPoint& p = points_[r.point];
    struct Release {
      const fs::path& dir;
      const std::string& id;
      ~Release() { sweep_folder::releasePoint(dir, id); }
    } release{dir_, p.id};
    const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    std::error_code ec;
    PointState s = scanPoint(dir_, p.id);
    // A worker stopped by SIGINT/SIGTERM/SIGHUP (Ctrl-C, scancel, a preempted Slurm task
    // signals every process of the job), or killed while the sweep itself is being stopped, was
    // interrupted: its point stays pending, for the next run.
    const bool stopped =
        WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM ||
                                WTERMSIG(status) == SIGHUP || g_interrupted != 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && s.status == "complete") {
      fs::remove(dir_ / "failed" / (p.id + ".json"), ec);
      fs::remove(dir_ / "failed" / (p.id + ".log"), ec);
      for (const auto& run : s.record["runs"]) {
        if (run.value("from", "") != p.id) continue;
        ++counts_.runs_here;
        holders_.emplace(run.value("run", ""), p.id);
      }
    } else if (s.status != "complete" && (stopped || g_interrupted != 0)) {
      fs::remove_all(r.partial, ec);
      if (!options_.quiet) {
        progress_->finish();
        std::fprintf(stderr, "octane: sweep '%s': point %zu (%s) interrupted; it stays pending\n",
                     name_.c_str(), p.index, p.id.c_str());
      }
      g_interrupted = 1;  // a worker stopped from outside stops the sweep too
      states_[r.point] = scanPoint(dir_, p.id);
      return;
    } else {
      const std::string message = recordFailure(dir_, p, status, seconds, r.partial);
      fs::remove_all(r.partial, ec);
      s = scanPoint(dir_, p.id);
      if (!options_.quiet) {
        progress_->finish();
        std::fprintf(stderr, "octane: sweep '%s': point %zu (%s) failed: %s\n", name_.c_str(),
                     p.index, p.id.c_str(), message.c_str());
      }
    }
    states_[r.point] = s;
    ++counts_.ran;
  }

  /// Keeps `jobs` workers busy until this shard's points are done or an interrupt stops them.
  /// A point another process holds is looked at again every half second: it is done when that
  /// process completes it, and this process's when the other's claim goes stale.
  void superviseWorkers() {
    std::vector<std::size_t> queue(todo_.rbegin(), todo_.rend());  // next point at the back
    std::vector<std::size_t> elsewhere;
    bool stopping = false;
    auto last_manifest = Clock::now();
    auto last_look = Clock::now();
    while (((!queue.empty() || !elsewhere.empty()) && !g_interrupted) || !running_.empty()) {
      while (!g_interrupted && running_.size() < static_cast<std::size_t>(options_.jobs) &&
             !queue.empty()) {
        const std::size_t i = queue.back();
        queue.pop_back();
        if (!launch(i) && states_[i].status != "complete" && states_[i].status != "failed") {
          elsewhere.push_back(i);
        }
      }
      if (queue.empty() && !elsewhere.empty() && Clock::now() - last_look > kLookAgain) {
        last_look = Clock::now();
        for (std::size_t i : elsewhere) queue.push_back(i);  // claimed again, or done
        elsewhere.clear();
        recount();
      }
      if (g_interrupted && !stopping) {
        // Stop the running workers; their points stay pending.
        for (const auto& [child, r] : running_) ::kill(child, SIGTERM);
        stopping = true;
      }
      if (running_.empty() && (g_interrupted || (queue.empty() && elsewhere.empty()))) break;
      int status = 0;
      const pid_t pid = running_.empty() ? 0 : ::waitpid(-1, &status, WNOHANG);
      if (Clock::now() - last_manifest > std::chrono::seconds(2)) {
        for (const auto& [child, r] : running_) sweep_folder::heartbeat(dir_, points_[r.point].id);
        writeManifest();
        last_manifest = Clock::now();
      }
      if (pid == 0) {
        // Nothing finished: report progress on its own timer (long points, a Slurm log).
        progress_->update(counts_.complete, counts_.failed, running_.size(), counts_.ran,
                          todo_.size() - counts_.ran);
        ::usleep(20000);
        continue;
      }
      if (pid < 0) {
        if (errno == EINTR) continue;
        break;
      }
      if (running_.count(pid) == 0) continue;
      finished(pid, status);
      recount();
      progress_->update(counts_.complete, counts_.failed, running_.size(), counts_.ran,
                        todo_.size() - counts_.ran, false);
    }
  }

  /// Other shards may have finished meanwhile: look again, and merge when nothing is pending.
  void mergeWhenNothingIsPending() {
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (states_[i].status != "complete" && states_[i].status != "failed") {
        states_[i] = scanPoint(dir_, points_[i].id, Check::Sizes);
      }
    }
    writeManifest(true);
    if (counts_.pending + counts_.damaged != 0) return;
    const SweepCounts merged = mergeSweep(dir_);
    counts_.complete = merged.complete;
    counts_.failed = merged.failed;
    counts_.pending = merged.pending;
    counts_.runs = merged.runs;
    counts_.shared = merged.shared;
    counts_.failed_runs = merged.failed_runs;
    counts_.merged = true;
  }

  const std::vector<SweepPoint>& points_;
  const SweepRunOptions& options_;
  const fs::path dir_;
  const Json header_;
  const Json list_;
  const std::string name_;
  const std::string host_;
  const pid_t self_;
  const std::string exe_;
  std::vector<PointState> states_;  // each point's own folder
  std::vector<std::string> ids_;
  std::map<std::string, PointState> outside_;   // points outside the sweep runs are shared from
  std::map<std::string, std::string> holders_;  // run id -> the point holding it
  std::vector<std::size_t> todo_;
  SweepCounts counts_;
  std::map<pid_t, Running> running_;
  SweepProgress* progress_ = nullptr;
};

}  // namespace

void SweepRunOptions::validate() const {
  if (jobs < 1)
    throw Error("--jobs: expected a positive number of worker processes, got " +
                std::to_string(jobs));
  if (shards < 1 || shard < 0 || shard >= shards) {
    throw Error("--shard: expected I/K with 0 <= I < K, got " + std::to_string(shard) + "/" +
                std::to_string(shards));
  }
  if (output.empty()) throw Error("--output: expected a folder");
  if (!(progress_interval > 0))
    throw Error("--progress-interval: expected a positive number of seconds");
}

// ---------------------------------------------------------------------------------------------

SweepCounts runSweep(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                     const SweepRunOptions& options) {
  options.validate();
  return SweepRun(spec, points, options).run();
}

int runSweepPoint(const fs::path& partial, const fs::path& final,
                  const ExperimentRegistry& registry) {
  Json point = readJson(partial / "point.json");
  const auto start = Clock::now();
  const std::string started = utcTimestamp();
  Experiment e = loadExperiment(partial / "config.toml", registry);
  e.source = final / "config.toml";  // where the metadata will find it
  Json controllers = Json::array();
  for (const auto& c : e.controllers) controllers.push_back(c->name());
  // The runs another point holds are not run here (point.json: runs[].from).
  const std::string id = point.value("id", "");
  std::set<std::string> shared;
  if (!point.contains("runs") || !point["runs"].is_array()) {
    throw Error((partial / "point.json").string() + ": no run list");
  }
  for (const auto& r : point["runs"]) {
    if (r.value("from", "") != id) shared.insert(r.value("controller", ""));
  }
  e.controllers.erase(std::remove_if(e.controllers.begin(), e.controllers.end(),
                                     [&](const auto& c) { return shared.count(c->name()) > 0; }),
                      e.controllers.end());
  point["columns"] = e.table_columns;
  point["baseline"] = e.table_baseline;
  // The point's own comparison tables list its own runs; a relative table needs its baseline
  // among them (the sweep's table_relative.* has every row).
  if (shared.count(e.table_baseline) > 0) e.table_baseline.clear();
  if (!e.controllers.empty()) {
    ExperimentOutput out = runExperiment(e, partial);
    std::vector<std::string> keys;
    for (const auto& m : out.metrics) {
      for (const auto& v : m.named()) {
        if (std::find(keys.begin(), keys.end(), v.key) == keys.end()) keys.push_back(v.key);
      }
    }
    writeFileAtomically(partial / sweep_folder::kRunsFile,
                        makeComparisonTable(out.metrics, keys).csv());
  }
  point["status"] = "complete";
  point["started"] = started;
  point["finished"] = utcTimestamp();
  point["seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  point["host"] = fileSafeHostName();
  point["results"] = e.settings.name;
  point["controllers"] = controllers;
  std::error_code ec;
  fs::remove(partial / "log.txt", ec);
  // point.json, written last, lists every file of the point with its size and SHA-256: resume,
  // merge and `octane sweep verify` check them, so damage is never published.
  point["files"] = sweep_folder::fileList(partial);
  writeJsonAtomically(partial / "point.json", point);
  fs::rename(partial, final, ec);
  if (ec) {
    // Someone else completed the same point first (two shards, a requeued task): keep theirs.
    if (fs::exists(final / "point.json")) {
      fs::remove_all(partial, ec);
      return 0;
    }
    throw Error("cannot rename '" + partial.string() + "' to '" + final.string() +
                "': " + ec.message());
  }
  return 0;
}

}  // namespace octane::experiments
