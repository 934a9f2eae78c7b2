#include "sweep_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <system_error>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/experiment.hpp"
#include "octane/experiments/harness/files.hpp"

namespace octane::experiments::sweep_folder {

namespace fs = std::filesystem;

namespace {

Json pointEntry(const Json& point, const PointState& s) {
  Json e = Json::object();
  e["index"] = point["index"];
  e["id"] = point["id"];
  if (point.contains("sweep_id")) e["sweep_id"] = point["sweep_id"];
  e["parameters"] = point["parameters"];
  e["status"] = s.status;
  e["folder"] = "points/" + point["id"].get<std::string>();
  if (!s.problem.empty()) e["problem"] = s.problem;
  // Where each controller's row comes from: the point's own run or the point it is shared from.
  if (s.own == "complete" && s.record.contains("runs")) {
    e["runs"] = s.record["runs"];
  } else if (point.contains("runs")) {
    e["runs"] = point["runs"];
  }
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

}  // namespace

Json readJson(const fs::path& p) {
  const std::string text = readTextFile(p);
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    throw Error(p.string() + ": not valid JSON (" + e.what() + ")");
  }
}

void writeJsonAtomically(const fs::path& p, const Json& j) {
  writeFileAtomically(p, j.dump(2) + "\n");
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

namespace {

PointState scanOwn(const fs::path& dir, const std::string& id, Check check) {
  PointState s;
  std::error_code ec;
  const fs::path folder = dir / "points" / id;
  const fs::path complete = folder / "point.json";
  if (fs::exists(complete, ec)) {
    try {
      s.record = readJson(complete);
      s.problem = checkPointFiles(folder, s.record, check);
      if (s.problem.empty() && !(s.record.contains("runs") && s.record["runs"].is_array())) {
        s.problem = complete.string() + ": no run list (written by an older octane)";
      }
    } catch (const Error& e) {
      s.record = Json::object();
      s.problem = e.what();
    }
    s.status = s.problem.empty() ? "complete" : "damaged";
    return s;
  }
  if (fs::exists(folder, ec)) {
    // A point folder appears by a rename only after point.json is in it.
    s.status = "damaged";
    s.problem = folder.string() + ": no point.json";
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

}  // namespace

PointState scanPoint(const fs::path& dir, const std::string& id, Check check) {
  PointState s = scanOwn(dir, id, check);
  s.own = s.status;
  return s;
}

RunSource findRun(const std::string& id, const Json& record, const Json& run,
                  const StateOf& state_of) {
  RunSource source;
  source.point = id;
  source.record = &record;
  const std::string run_id = run.value("run", "");
  Json entry = run;
  for (int depth = 0; depth < 16; ++depth) {
    const std::string from = entry.value("from", "");
    if (from == source.point) return source;
    if (from.empty() || !pathComponentProblem(from).empty()) {
      source.status = "damaged";
      source.problem = "point " + source.point + ": point.json: a run without a valid source";
      return source;
    }
    const PointState& s = state_of(from);
    source.point = from;
    if (s.own != "complete") {
      source.status = s.own == "failed" || s.own == "damaged" ? s.own : "pending";
      source.problem = s.problem;
      return source;
    }
    source.record = &s.record;
    const Json& runs = s.record["runs"];
    const auto it = std::find_if(runs.begin(), runs.end(),
                                 [&](const Json& r) { return r.value("run", "") == run_id; });
    if (it == runs.end()) {
      source.status = "damaged";
      source.problem = "point " + from + " does not have the run " + run_id;
      return source;
    }
    entry = *it;
  }
  source.status = "damaged";
  source.problem = "run " + run_id + ": shared through more than 16 points";
  return source;
}

void resolveShared(const std::vector<std::string>& ids, std::vector<PointState>& states,
                   const StateOf& outside) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < ids.size(); ++i) index.emplace(ids[i], i);
  // Sources are looked up by their own state (and record), which this loop does not change.
  const StateOf state_of = [&](const std::string& id) -> const PointState& {
    const auto it = index.find(id);
    return it == index.end() ? outside(id) : states[it->second];
  };
  std::vector<std::size_t> rerun;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    PointState& s = states[i];
    if (s.own != "complete") continue;
    for (const auto& run : s.record["runs"]) {
      if (run.value("from", "") == ids[i]) continue;
      const RunSource source = findRun(ids[i], s.record, run, state_of);
      if (source.status == "complete") continue;
      s.status = source.status;
      s.problem = "the run of '" + run.value("controller", "") + "' is shared from point " +
                  source.point + ", which is " + source.status;
      if (!source.problem.empty()) s.problem.append(" (").append(source.problem).append(")");
      // Another sweep's point: nothing of this sweep re-runs it, so this point runs again.
      if (index.count(source.point) == 0) rerun.push_back(i);
      break;
    }
  }
  for (std::size_t i : rerun) states[i].own = states[i].status = "damaged";
}

Json manifest(const Json& header, const Json& points, const std::vector<PointState>& states) {
  Json m = header;
  std::size_t runs = 0;    // controller runs the complete points hold
  std::size_t shared = 0;  // rows shared from another point's run
  std::size_t complete = 0;
  std::size_t failed = 0;
  std::size_t damaged = 0;
  Json entries = Json::array();
  for (std::size_t i = 0; i < states.size(); ++i) {
    complete += states[i].status == "complete";
    failed += states[i].status == "failed";
    damaged += states[i].status == "damaged";
    if (states[i].status == "complete") {
      for (const auto& r : states[i].record["runs"]) {
        if (r.value("from", "") == points[i].value("id", "")) {
          ++runs;
        } else {
          ++shared;
        }
      }
    }
    entries.push_back(pointEntry(points[i], states[i]));
  }
  m["counts"] = {{"total", states.size()},
                 {"complete", complete},
                 {"failed", failed},
                 {"damaged", damaged},
                 {"pending", states.size() - complete - failed - damaged},
                 {"runs", runs},
                 {"shared", shared}};
  m["points"] = std::move(entries);
  return m;
}

namespace {

fs::path claimPath(const fs::path& dir, const std::string& id) {
  return dir / "claims" / (id + ".claim");
}

/// Whether the claim file is stale: its heartbeat too old, or its owner gone from this host.
bool staleClaim(const fs::path& claim, const std::string& host) {
  std::error_code ec;
  const auto written = fs::last_write_time(claim, ec);
  if (ec) return false;  // gone meanwhile: the caller retries
  const double age =
      std::chrono::duration<double>(fs::file_time_type::clock::now() - written).count();
  if (age > kClaimStaleSeconds) return true;
  try {
    const Json owner = readJson(claim);
    if (owner.value("host", "") == host) {
      const long pid = owner.value("pid", 0L);
      return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
    }
  } catch (const Error&) {
    // Being written (a claim is written right after its exclusive create): not stale.
  }
  return false;
}

bool createClaim(const fs::path& claim, const std::string& host, long pid) {
  const int fd = ::open(claim.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return false;
    throw Error(claim.string() + ": cannot be created (" + std::strerror(errno) + ")");
  }
  const std::string text = Json{{"host", host}, {"pid", pid}}.dump() + "\n";
  const ssize_t written = ::write(fd, text.data(), text.size());
  ::close(fd);
  if (written != static_cast<ssize_t>(text.size())) {
    throw Error(claim.string() + ": cannot be written");
  }
  return true;
}

}  // namespace

Json fileList(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), folder);
    if (relative == "point.json") continue;
    files.push_back(relative);
  }
  std::sort(files.begin(), files.end());
  Json list = Json::array();
  for (const auto& f : files) {
    list.push_back({{"path", f.generic_string()},
                    {"size", fs::file_size(folder / f)},
                    {"sha256", sha256File(folder / f)}});
  }
  return list;
}

std::string checkPointFiles(const fs::path& folder, const Json& record, Check check) {
  const fs::path listed_in = folder / "point.json";
  if (!record.contains("files") || !record["files"].is_array()) {
    return listed_in.string() + ": no file list (written by an older octane, or cut short)";
  }
  for (const auto& f : record["files"]) {
    const std::string relative = f.value("path", "");
    if (relative.empty() || relative.find("..") != std::string::npos || relative[0] == '/') {
      return listed_in.string() + ": a file entry without a valid path";
    }
    const fs::path path = folder / relative;
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (ec) return path.string() + ": missing (listed in point.json)";
    const auto expected = f.value("size", static_cast<std::uintmax_t>(0));
    if (size != expected) {
      return path.string() + ": " + std::to_string(size) + " bytes, point.json lists " +
             std::to_string(expected);
    }
    if (check == Check::Contents && sha256File(path) != f.value("sha256", "")) {
      return path.string() + ": its SHA-256 differs from point.json's (the file was changed)";
    }
  }
  return "";
}

bool claimPoint(const fs::path& dir, const std::string& id, const std::string& host, long pid) {
  std::error_code ec;
  fs::create_directories(dir / "claims", ec);
  const fs::path claim = claimPath(dir, id);
  if (createClaim(claim, host, pid)) return true;
  if (!staleClaim(claim, host)) return false;
  // Take a stale claim over: whoever renames it away first creates the new one.
  const fs::path aside = dir / "claims" / (".stale-" + id + "-" + host + "-" + std::to_string(pid));
  fs::rename(claim, aside, ec);
  if (ec) return false;
  fs::remove(aside, ec);
  return createClaim(claim, host, pid);
}

void heartbeat(const fs::path& dir, const std::string& id) {
  std::error_code ec;
  fs::last_write_time(claimPath(dir, id), fs::file_time_type::clock::now(), ec);
}

void releasePoint(const fs::path& dir, const std::string& id) {
  std::error_code ec;
  fs::remove(claimPath(dir, id), ec);
}

std::string sha256Hex(const std::string& bytes) { return experiments::sha256Hex(bytes); }

}  // namespace octane::experiments::sweep_folder
