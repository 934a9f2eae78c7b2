#include "octane/experiments/sweep_runner.hpp"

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

#include "octane/experiments/build_info.hpp"
#include "octane/experiments/comparison_table.hpp"
#include "octane/experiments/experiment.hpp"
#include "octane/experiments/metrics.hpp"
#include "octane/experiments/recorder.hpp"

namespace octane::experiments {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

namespace {

std::string hostName() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "host";
  std::string h = buffer;
  for (char& c : h) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-')) c = '_';
  }
  return h;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

Json readJson(const fs::path& p) {
  const std::string text = readText(p);
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    throw Error(p.string() + ": not valid JSON (" + e.what() + ")");
  }
}

void writeJsonAtomically(const fs::path& p, const Json& j) {
  writeFileAtomically(p, j.dump(2) + "\n");
}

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

/// What is on disk for one point.
struct PointState {
  std::string status = "pending";  // "complete" | "failed" | "pending"
  Json record;                     // point.json or failed/<id>.json
};

PointState scanPoint(const fs::path& dir, const std::string& id) {
  PointState s;
  std::error_code ec;
  const fs::path complete = dir / "points" / id / "point.json";
  if (fs::exists(complete, ec)) {
    s.status = "complete";
    try {
      s.record = readJson(complete);
    } catch (const Error&) {
      s.record = Json::object();
    }
    return s;
  }
  const fs::path failed = dir / "failed" / (id + ".json");
  if (fs::exists(failed, ec)) {
    s.status = "failed";
    try {
      s.record = readJson(failed);
    } catch (const Error&) {
      s.record = Json::object();
    }
  }
  return s;
}

Json pointEntry(const Json& point, const PointState& s) {
  Json e = Json::object();
  e["index"] = point["index"];
  e["id"] = point["id"];
  e["parameters"] = point["parameters"];
  e["status"] = s.status;
  e["folder"] = "points/" + point["id"].get<std::string>();
  if (s.status == "complete") {
    for (const char* k : {"started", "finished", "seconds", "results", "host"}) {
      if (s.record.contains(k)) e[k] = s.record[k];
    }
  } else if (s.status == "failed") {
    for (const char* k : {"message", "exit", "log", "seconds", "finished"}) {
      if (s.record.contains(k)) e[k] = s.record[k];
    }
  }
  return e;
}

/// The manifest from its header (everything but the points) and the points' states.
Json manifest(const Json& header, const Json& points, const std::vector<PointState>& states) {
  Json m = header;
  std::size_t complete = 0;
  std::size_t failed = 0;
  Json entries = Json::array();
  for (std::size_t i = 0; i < states.size(); ++i) {
    complete += states[i].status == "complete";
    failed += states[i].status == "failed";
    entries.push_back(pointEntry(points[i], states[i]));
  }
  m["counts"] = {{"total", states.size()},
                 {"complete", complete},
                 {"failed", failed},
                 {"pending", states.size() - complete - failed}};
  m["points"] = std::move(entries);
  return m;
}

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
  h["revision"] = buildInfo().git_revision;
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

Json pointList(const std::vector<SweepPoint>& points) {
  Json list = Json::array();
  for (const auto& p : points)
    list.push_back({{"index", p.index}, {"id", p.id}, {"parameters", p.parameters}});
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

void checkWritableFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw Error("--output " + dir.string() + ": cannot create the folder (" + ec.message() + ")");
  }
  const fs::path probe = dir / (".write-test-" + std::to_string(::getpid()));
  {
    std::ofstream f(probe);
    if (!f || !(f << "x")) throw Error("--output " + dir.string() + ": the folder is not writable");
  }
  fs::remove(probe, ec);
}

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

void writeFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path aside = path.parent_path() / ("." + path.filename().string() + ".tmp-" +
                                               hostName() + "-" + std::to_string(::getpid()));
  writeTextFile(aside, text);
  std::error_code ec;
  fs::rename(aside, path, ec);
  if (ec) {
    fs::remove(aside, ec);
    throw Error("cannot rename a file into '" + path.string() + "'");
  }
}

std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  bool any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) {
        row.push_back(field);
        rows.push_back(row);
      }
      row.clear();
      field.clear();
      any = false;
    } else {
      field += c;
      any = true;
    }
  }
  if (any || !field.empty()) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Running

SweepCounts runSweep(const SweepSpec& spec, const std::vector<SweepPoint>& points,
                     const SweepRunOptions& options) {
  options.validate();
  const fs::path dir = options.output;
  checkWritableFolder(dir);
  fs::create_directories(dir / "points");
  fs::create_directories(dir / "failed");
  const Json header = sweepHeader(spec, points);
  const Json list = pointList(points);
  const std::string name = header["experiment"].get<std::string>();

  // A different sweep in the same folder would mix tables: refuse it.
  if (fs::exists(dir / "sweep.json")) {
    const Json old = readJson(dir / "sweep.json");
    const Json& old_points = old.contains("points") ? old["points"] : Json::array();
    bool same = old_points.size() == points.size();
    for (std::size_t i = 0; same && i < points.size(); ++i) {
      same = old_points[i].value("id", "") == points[i].id;
    }
    if (!same) {
      throw Error(
          "--output " + dir.string() +
          ": holds a different sweep (its sweep.json lists other "
          "points: another file, other --set values or another build); choose another folder");
    }
  }

  std::vector<PointState> states;
  states.reserve(points.size());
  for (const auto& p : points) states.push_back(scanPoint(dir, p.id));

  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(options.shards)) != options.shard) continue;
    if (states[i].status == "complete") continue;
    if (states[i].status == "failed" && !options.retry_failed) continue;
    todo.push_back(i);
  }
  // Left-overs of a killed earlier attempt at this shard's points.
  {
    std::set<std::string> mine;
    for (std::size_t i : todo) mine.insert(points[i].id);
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir / "points", ec)) {
      const std::string f = entry.path().filename().string();
      if (f.rfind(".partial-", 0) == 0 && f.size() >= 9 + 16 && mine.count(f.substr(9, 16)) > 0) {
        fs::remove_all(entry.path(), ec);
      }
    }
  }
  writeJsonAtomically(dir / "sweep.json", manifest(header, list, states));

  SweepCounts counts;
  counts.total = points.size();
  auto recount = [&] {
    counts.complete = counts.failed = 0;
    for (const auto& s : states) {
      counts.complete += s.status == "complete";
      counts.failed += s.status == "failed";
    }
    counts.pending = counts.total - counts.complete - counts.failed;
  };
  recount();

  struct Running {
    std::size_t point;
    fs::path partial;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  SweepProgress progress(name, points.size(), counts.complete + counts.failed, options.quiet,
                         options.progress_interval);
  if (!options.quiet) {
    std::fprintf(
        stderr,
        "octane: sweep '%s': %zu points (%zu complete, %zu failed), running %zu on %d worker%s%s\n",
        name.c_str(), points.size(), counts.complete, counts.failed, todo.size(), options.jobs,
        options.jobs == 1 ? "" : "s",
        options.shards > 1 ? (" (shard " + std::to_string(options.shard) + "/" +
                              std::to_string(options.shards) + ")")
                                 .c_str()
                           : "");
  }

  g_interrupted = 0;
  struct sigaction action {};
  action.sa_handler = onSweepInterrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {};
  struct sigaction old_term {};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);

  const std::string host = hostName();
  const pid_t self = ::getpid();
  std::size_t next = 0;
  auto last_manifest = Clock::now();
  const std::string exe = options.executable.string();

  auto launch = [&](std::size_t i) {
    const SweepPoint& p = points[i];
    const fs::path partial =
        dir / "points" / (".partial-" + p.id + "-" + host + "-" + std::to_string(self));
    std::error_code ec;
    fs::remove_all(partial, ec);
    fs::create_directories(partial);
    writeTextFile(partial / "config.toml", formatToml(p.config));
    Json draft = {{"index", p.index},
                  {"id", p.id},
                  {"parameters", p.parameters},
                  {"repetition", p.repetition},
                  {"revision", header["revision"]}};
    writeTextFile(partial / "point.json", draft.dump(2) + "\n");
    const fs::path final_dir = dir / "points" / p.id;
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
    running[pid] = Running{i, partial, Clock::now()};
  };

  auto finished = [&](pid_t pid, int status) {
    const Running r = running.at(pid);
    running.erase(pid);
    const SweepPoint& p = points[r.point];
    const double seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    std::error_code ec;
    PointState s = scanPoint(dir, p.id);
    // A worker stopped by SIGINT/SIGTERM/SIGHUP (Ctrl-C, scancel, a preempted Slurm task
    // signals every process of the job), or killed while the sweep itself is being stopped, was
    // interrupted: its point stays pending, for the next run.
    const bool stopped =
        WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM ||
                                WTERMSIG(status) == SIGHUP || g_interrupted != 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && s.status == "complete") {
      fs::remove(dir / "failed" / (p.id + ".json"), ec);
      fs::remove(dir / "failed" / (p.id + ".log"), ec);
    } else if (s.status != "complete" && (stopped || g_interrupted != 0)) {
      fs::remove_all(r.partial, ec);
      if (!options.quiet) {
        progress.finish();
        std::fprintf(stderr, "octane: sweep '%s': point %zu (%s) interrupted; it stays pending\n",
                     name.c_str(), p.index, p.id.c_str());
      }
      g_interrupted = 1;  // a worker stopped from outside stops the sweep too
      states[r.point] = scanPoint(dir, p.id);
      return;
    } else {
      const std::string log = readText(r.partial / "log.txt");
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
      fs::remove_all(r.partial, ec);
      s = scanPoint(dir, p.id);
      if (!options.quiet) {
        progress.finish();
        std::fprintf(stderr, "octane: sweep '%s': point %zu (%s) failed: %s\n", name.c_str(),
                     p.index, p.id.c_str(), message.c_str());
      }
    }
    states[r.point] = s;
    ++counts.ran;
  };

  bool stopping = false;
  while ((next < todo.size() && !g_interrupted) || !running.empty()) {
    while (!g_interrupted && running.size() < static_cast<std::size_t>(options.jobs) &&
           next < todo.size()) {
      launch(todo[next++]);
    }
    if (g_interrupted && !stopping) {
      // Stop the running workers; their points stay pending.
      for (const auto& [child, r] : running) ::kill(child, SIGTERM);
      stopping = true;
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid == 0) {
      // Nothing finished: report progress on its own timer (long points, a Slurm log).
      progress.update(counts.complete, counts.failed, running.size(), counts.ran,
                      todo.size() - counts.ran);
      ::usleep(20000);
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (running.count(pid) == 0) continue;
    finished(pid, status);
    recount();
    progress.update(counts.complete, counts.failed, running.size(), counts.ran,
                    todo.size() - counts.ran, false);
    if (Clock::now() - last_manifest > std::chrono::seconds(2)) {
      writeJsonAtomically(dir / "sweep.json", manifest(header, list, states));
      last_manifest = Clock::now();
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  counts.interrupted = g_interrupted != 0;
  recount();
  progress.update(counts.complete, counts.failed, 0, counts.ran, todo.size() - counts.ran, true);
  progress.finish();
  writeJsonAtomically(dir / "sweep.json", manifest(header, list, states));
  if (counts.interrupted) return counts;

  // Other shards may have finished meanwhile: look again before deciding to merge.
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (states[i].status == "pending") states[i] = scanPoint(dir, points[i].id);
  }
  recount();
  if (counts.pending == 0) {
    const SweepCounts merged = mergeSweep(dir);
    counts.complete = merged.complete;
    counts.failed = merged.failed;
    counts.pending = merged.pending;
    counts.merged = true;
  }
  return counts;
}

int runSweepPoint(const fs::path& partial, const fs::path& final,
                  const ExperimentRegistry& registry) {
  Json point = readJson(partial / "point.json");
  const auto start = Clock::now();
  const std::string started = utcTimestamp();
  Experiment e = loadExperiment(partial / "config.toml", registry);
  e.source = final / "config.toml";  // where the metadata will find it
  ExperimentOutput out = runExperiment(e, partial);
  point["status"] = "complete";
  point["started"] = started;
  point["finished"] = utcTimestamp();
  point["seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  point["host"] = hostName();
  point["results"] = e.settings.name;
  Json controllers = Json::array();
  for (const auto& c : e.controllers) controllers.push_back(c->name());
  point["controllers"] = controllers;
  writeJsonAtomically(partial / "point.json", point);
  std::error_code ec;
  fs::remove(partial / "log.txt", ec);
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

// ---------------------------------------------------------------------------------------------
// Merging

namespace {

std::string cellText(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  return v.dump();
}

double parseNumber(const std::string& s) {
  if (s.empty() || s == "n/a") return NAN;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? NAN : x;
}

std::string shortNumber(double x, int digits = 4) {
  if (std::isnan(x)) return "n/a";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
  return buffer;
}

struct Row {
  std::size_t point;  // index into the manifest's points
  std::string controller;
  std::vector<std::string> cells;  // metric values as written (full precision)
};

struct Tables {
  std::vector<std::string> metrics;
  std::map<std::string, std::string> units;
  std::vector<Row> rows;
};

std::string columnHeader(const std::string& key, const std::map<std::string, std::string>& units) {
  const auto it = units.find(key);
  return it == units.end() || it->second.empty() ? key : key + " [" + it->second + "]";
}

std::string markdownTable(const std::vector<std::string>& head,
                          const std::vector<std::vector<std::string>>& body) {
  auto escape = [](std::string s) {
    std::string out;
    for (char c : s) {
      if (c == '|') out += '\\';
      out += c;
    }
    return out;
  };
  std::string out = "|";
  for (const auto& h : head) {
    out += ' ';
    out += escape(h);
    out += " |";
  }
  out += "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : body) {
    out += "|";
    for (const auto& c : r) {
      out += ' ';
      out += escape(c);
      out += " |";
    }
    out += "\n";
  }
  return out;
}

/// "key [unit]" in LaTeX: the key escaped, the unit typeset as a unit (us as a microsecond).
std::string latexHeader(const std::string& text) {
  const auto open = text.rfind(" [");
  if (open == std::string::npos || text.empty() || text.back() != ']') return escapeLatex(text);
  return escapeLatex(text.substr(0, open)) + " [" +
         latexUnit(text.substr(open + 2, text.size() - open - 3)) + "]";
}

std::string latexTable(const std::vector<std::string>& head,
                       const std::vector<std::vector<std::string>>& body,
                       std::size_t text_columns) {
  std::string out = "\\begin{tabular}{" + std::string(text_columns, 'l') +
                    std::string(head.size() - text_columns, 'r') + "}\n\\toprule\n";
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (i > 0) out += " & ";
    out += latexHeader(head[i]);
  }
  out += " \\\\\n\\midrule\n";
  for (const auto& r : body) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (i > 0) out += " & ";
      out += r[i];
    }
    out += " \\\\\n";
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  return out;
}

std::string csvLine(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    out += csvField(fields[i]);
  }
  out += '\n';
  return out;
}

bool isTiming(const std::string& key) { return key.rfind("compute_", 0) == 0; }

}  // namespace

SweepCounts mergeSweep(const fs::path& dir) {
  const fs::path manifest_path = dir / "sweep.json";
  if (!fs::exists(manifest_path)) {
    throw Error(dir.string() + ": no sweep.json (expected the output folder of `octane sweep`)");
  }
  const Json old = readJson(manifest_path);
  if (old.value("format", "") != "octane-sweep-1" || !old.contains("points") ||
      !old["points"].is_array()) {
    throw Error(manifest_path.string() +
                ": expected an octane sweep manifest (format octane-sweep-1)");
  }
  Json header = old;
  header.erase("points");
  header.erase("counts");
  const Json& points = old["points"];
  std::vector<PointState> states;
  states.reserve(points.size());
  for (const auto& p : points) states.push_back(scanPoint(dir, p["id"].get<std::string>()));
  const Json m = manifest(header, points, states);
  writeJsonAtomically(manifest_path, m);

  SweepCounts counts;
  counts.total = points.size();
  counts.complete = m["counts"]["complete"].get<std::size_t>();
  counts.failed = m["counts"]["failed"].get<std::size_t>();
  counts.pending = m["counts"]["pending"].get<std::size_t>();
  counts.merged = true;

  const std::vector<std::string> parameters = header["parameters"].get<std::vector<std::string>>();
  Tables t;
  bool have_units = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (states[i].status != "complete") continue;
    const std::string id = points[i]["id"].get<std::string>();
    const std::string results = states[i].record.value("results", "");
    const fs::path folder = dir / "points" / id / results;
    const auto csv = parseCsv(readText(folder / "comparison.csv"));
    if (csv.empty()) throw Error((folder / "comparison.csv").string() + ": missing or empty");
    const std::vector<std::string>& head = csv[0];
    std::vector<std::size_t> where(t.metrics.size(), std::string::npos);
    for (std::size_t c = 1; c < head.size(); ++c) {
      auto it = std::find(t.metrics.begin(), t.metrics.end(), head[c]);
      if (it == t.metrics.end()) {
        t.metrics.push_back(head[c]);
        where.push_back(c);
      } else {
        where[static_cast<std::size_t>(it - t.metrics.begin())] = c;
      }
    }
    for (std::size_t r = 1; r < csv.size(); ++r) {
      Row row{i, csv[r].empty() ? "" : csv[r][0], {}};
      for (std::size_t k = 0; k < t.metrics.size(); ++k) {
        row.cells.push_back(where[k] < csv[r].size() ? csv[r][where[k]] : "");
      }
      t.rows.push_back(std::move(row));
      if (!have_units) {
        // Units from the first run's metadata.
        const fs::path meta = folder / fileSafeName(t.rows.back().controller) / "metadata.json";
        if (fs::exists(meta)) {
          const Json j = readJson(meta);
          if (j.contains("metrics") && j["metrics"].is_object()) {
            for (const auto& [k, v] : j["metrics"].items()) t.units[k] = v.value("unit", "");
          }
          have_units = true;
        }
      }
    }
  }
  for (auto& row : t.rows) row.cells.resize(t.metrics.size());

  // table.*: one row per (point, controller).
  {
    std::vector<std::string> head = {"point"};
    head.insert(head.end(), parameters.begin(), parameters.end());
    head.emplace_back("controller");
    std::string csv = csvLine([&] {
      std::vector<std::string> h = head;
      h.insert(h.end(), t.metrics.begin(), t.metrics.end());
      return h;
    }());
    std::vector<std::vector<std::string>> md;
    std::vector<std::vector<std::string>> tex;
    for (const auto& row : t.rows) {
      const Json& p = points[row.point];
      std::vector<std::string> fields = {p["id"].get<std::string>()};
      for (const auto& k : parameters)
        fields.push_back(p["parameters"].contains(k) ? cellText(p["parameters"][k]) : "");
      fields.push_back(row.controller);
      std::vector<std::string> m = fields;
      std::vector<std::string> l;
      for (const auto& f : fields) l.push_back(escapeLatex(f));
      for (const auto& c : row.cells) {
        fields.push_back(c);
        m.push_back(shortNumber(parseNumber(c)));
        l.push_back(latexNumber(parseNumber(c)));
      }
      csv += csvLine(fields);
      md.push_back(m);
      tex.push_back(l);
    }
    std::vector<std::string> pretty = head;
    for (const auto& k : t.metrics) pretty.push_back(columnHeader(k, t.units));
    writeFileAtomically(dir / "table.csv", csv);
    writeFileAtomically(dir / "table.md", markdownTable(pretty, md));
    writeFileAtomically(dir / "table.tex", latexTable(pretty, tex, head.size()));
  }

  // summary.*: repetitions aggregated.
  const bool repeated = header.contains("repetition") && header["repetition"].is_string();
  std::vector<std::string> grouping;
  for (const auto& k : parameters) {
    if (!repeated || k != header["repetition"].get<std::string>()) grouping.push_back(k);
  }
  struct Group {
    std::vector<std::string> key;
    std::string controller;
    std::vector<std::vector<double>> values;  // per metric
  };
  std::vector<Group> groups;
  for (const auto& row : t.rows) {
    const Json& p = points[row.point];
    std::vector<std::string> key;
    for (const auto& k : grouping)
      key.push_back(p["parameters"].contains(k) ? cellText(p["parameters"][k]) : "");
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return g.key == key && g.controller == row.controller;
    });
    if (it == groups.end()) {
      groups.push_back({key, row.controller, std::vector<std::vector<double>>(t.metrics.size())});
      it = groups.end() - 1;
    }
    for (std::size_t k = 0; k < t.metrics.size(); ++k) {
      const double x = parseNumber(row.cells[k]);
      if (!std::isnan(x)) it->values[k].push_back(x);
    }
  }
  auto median = [](const std::vector<double>& v) { return v.empty() ? NAN : quantile(v, 0.5); };
  if (repeated) {
    std::vector<std::string> head = grouping;
    head.emplace_back("controller");
    head.emplace_back("repetitions");
    std::vector<std::string> keys;
    for (const auto& k : t.metrics) {
      keys.push_back(k);
      if (isTiming(k)) {
        keys.push_back(k + ".p99");
        keys.push_back(k + ".spread");
      }
    }
    std::vector<std::string> csv_head = head;
    csv_head.insert(csv_head.end(), keys.begin(), keys.end());
    std::string csv = csvLine(csv_head);
    std::vector<std::vector<std::string>> md;
    std::vector<std::vector<std::string>> tex;
    for (const auto& g : groups) {
      std::vector<std::string> fields = g.key;
      fields.push_back(g.controller);
      std::size_t n = 0;
      for (const auto& v : g.values) n = std::max(n, v.size());
      fields.push_back(std::to_string(n));
      std::vector<std::string> m = fields;
      std::vector<std::string> l;
      for (const auto& f : fields) l.push_back(escapeLatex(f));
      for (std::size_t k = 0; k < t.metrics.size(); ++k) {
        std::vector<double> values = {median(g.values[k])};
        if (isTiming(t.metrics[k])) {
          const auto& v = g.values[k];
          values.push_back(v.empty() ? NAN : quantile(v, 0.99));
          values.push_back(v.empty() ? NAN
                                     : *std::max_element(v.begin(), v.end()) -
                                           *std::min_element(v.begin(), v.end()));
        }
        for (double x : values) {
          char buffer[40];
          std::snprintf(buffer, sizeof buffer, "%.17g", x);
          fields.push_back(std::isnan(x) ? "" : buffer);
          m.push_back(shortNumber(x));
          l.push_back(latexNumber(x));
        }
      }
      csv += csvLine(fields);
      md.push_back(m);
      tex.push_back(l);
    }
    std::vector<std::string> pretty = head;
    for (const auto& k : keys) {
      const auto dot = k.rfind('.');
      const bool derived = isTiming(k) && dot != std::string::npos &&
                           (k.substr(dot) == ".p99" || k.substr(dot) == ".spread");
      pretty.push_back(columnHeader(derived ? k.substr(0, dot) : k, t.units) +
                       (derived ? " " + k.substr(dot + 1) : ""));
    }
    writeFileAtomically(dir / "summary.csv", csv);
    writeFileAtomically(dir / "summary.md", markdownTable(pretty, md));
    writeFileAtomically(dir / "summary.tex", latexTable(pretty, tex, head.size()));
  }

  // pivot_<metric>.*
  std::set<std::string> used;
  for (const auto& pivot : header.value("pivots", Json::array())) {
    const std::string metric = pivot.value("metric", "");
    const std::string rows = pivot.value("rows", "");
    const std::string cols = pivot.value("columns", "");
    std::string controller = pivot.value("controller", "");
    const auto mk = std::find(t.metrics.begin(), t.metrics.end(), metric);
    if (mk == t.metrics.end()) continue;  // no complete point yet
    const std::size_t m = static_cast<std::size_t>(mk - t.metrics.begin());
    std::vector<std::string> row_values;
    std::vector<std::string> col_values;
    for (const auto& p : points) {
      const std::string r = cellText(p["parameters"].value(rows, Json(nullptr)));
      const std::string c = cellText(p["parameters"].value(cols, Json(nullptr)));
      if (std::find(row_values.begin(), row_values.end(), r) == row_values.end())
        row_values.push_back(r);
      if (std::find(col_values.begin(), col_values.end(), c) == col_values.end())
        col_values.push_back(c);
    }
    std::map<std::pair<std::string, std::string>, std::vector<double>> cells;
    for (const auto& row : t.rows) {
      if (!controller.empty() && row.controller != controller) continue;
      const Json& p = points[row.point]["parameters"];
      const double x = parseNumber(row.cells[m]);
      if (!std::isnan(x))
        cells[{cellText(p.value(rows, Json(nullptr))), cellText(p.value(cols, Json(nullptr)))}]
            .push_back(x);
    }
    std::vector<TableColumn> columns;
    const std::string unit = t.units.count(metric) ? t.units.at(metric) : "";
    for (const auto& c : col_values) columns.push_back({c, cols + " = " + c, unit});
    ComparisonTable table(columns, rows);
    for (const auto& r : row_values) {
      std::vector<double> values;
      for (const auto& c : col_values) {
        const auto it = cells.find({r, c});
        values.push_back(it == cells.end() ? NAN : median(it->second));
      }
      table.addRow(r, values);
    }
    std::string base = "pivot_" + fileSafeName(metric);
    for (int k = 2; used.count(base) > 0; ++k)
      base = "pivot_" + fileSafeName(metric) + "_" + std::to_string(k);
    used.insert(base);
    const std::string title = metric + (controller.empty() ? "" : " (" + controller + ")") +
                              " by " + rows + " (rows) and " + cols + " (columns)";
    writeFileAtomically(dir / (base + ".md"), "**" + title + "**\n\n" + table.markdown());
    writeFileAtomically(dir / (base + ".csv"), table.csv());
    writeFileAtomically(dir / (base + ".tex"), "% " + title + "\n" + table.latex());
  }
  return counts;
}

// ---------------------------------------------------------------------------------------------
// Slurm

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
  writeFileAtomically(copy, readText(spec.source));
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
  s += " --output " + shellQuote(out.string()) + " --jobs " + std::to_string(slurm.jobs) +
       " --shard \"${SLURM_ARRAY_TASK_ID}/" + std::to_string(shards) + "\"\n";
  const fs::path script = folder / "sweep.sbatch";
  writeFileAtomically(script, s);
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  return script;
}

}  // namespace octane::experiments
