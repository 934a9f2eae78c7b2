#include "sweep_folder.hpp"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "octane/core/error.hpp"
#include "octane/experiments/harness/files.hpp"

namespace octane::experiments::sweep_folder {

namespace fs = std::filesystem;

namespace {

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

}  // namespace octane::experiments::sweep_folder
