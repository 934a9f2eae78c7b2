// Linked against octane::nlopt of a build without NLopt (build_without_nlopt.sh): the adapter is
// there with its whole interface, says that NLopt is unavailable, and its solver refuses to be
// made with a message saying why. Exit code 0 when all of that holds.
#include <cstdio>
#include <string>

#include "octane/core/error.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"

int main() {
  int failed = 0;
  auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
    if (!ok) ++failed;
  };
  check(!octane::solvers::nloptAvailable(), "nloptAvailable() is false");
  check(octane::solvers::nloptAlgorithmNames().empty(), "no algorithm names");
  octane::solvers::NloptSettings bad;
  bad.max_evaluations = 0;
  try {
    bad.validate();
    check(false, "settings are still validated");
  } catch (const octane::Error& e) {
    check(std::string(e.what()).find("max_evaluations") != std::string::npos,
          "settings are still validated");
  }
  try {
    octane::solvers::NloptSolver solver;
    check(false, "the solver refuses to be made");
  } catch (const octane::Error& e) {
    std::printf("  %s\n", e.what());
    check(std::string(e.what()).find("not available in this build") != std::string::npos,
          "the solver refuses to be made, saying NLopt is not available in this build");
  }
  std::printf("%d passed, %d failed\n", 4 - failed, failed);
  return failed == 0 ? 0 : 1;
}
