#pragma once
// Runs the `octane` program (OCTANE_CLI) as a child process of a test, with its output captured.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "octane/experiments/harness/files.hpp"

#include "config_files.hpp"

namespace octane::experiments::test {

struct Result {
  int exit_code = -1;  ///< the exit status, or 128 + the signal that ended it
  std::string out;
  std::string err;
};

/// `octane ARGUMENTS` (a shell command line) with stdout and stderr in files of dir.
inline Result runOctane(const TempDir& dir, const std::string& arguments) {
  const auto out = dir.path() / "stdout.txt";
  const auto err = dir.path() / "stderr.txt";
  const std::string command = std::string("'") + OCTANE_CLI + "' " + arguments + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readFile(out);
  r.err = readFile(err);
  return r;
}

/// The path in single quotes, for the shell.
inline std::string q(const std::filesystem::path& p) {
  std::string out = "'";
  out += p.string();
  out += '\'';
  return out;
}

/// The table without the columns that hold wall-clock times (not reproducible).
inline std::vector<std::vector<std::string>> withoutTimes(const std::filesystem::path& csv) {
  const auto rows = parseCsv(readFile(csv));
  std::vector<std::vector<std::string>> out;
  if (rows.empty()) return out;
  std::vector<std::size_t> keep;
  for (std::size_t c = 0; c < rows[0].size(); ++c) {
    if (rows[0][c].rfind("compute_", 0) != 0) keep.push_back(c);
  }
  for (const auto& r : rows) {
    std::vector<std::string> row;
    for (std::size_t c : keep) row.push_back(c < r.size() ? r[c] : "");
    out.push_back(row);
  }
  return out;
}

}  // namespace octane::experiments::test
