#pragma once
// Runs the `octane` program (OCTANE_CLI) as a child process of a test, with its output captured.

#include <sys/wait.h>

#include <cstdlib>
#include <string>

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

}  // namespace octane::experiments::test
