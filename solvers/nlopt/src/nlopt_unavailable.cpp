// octane::nlopt in a build without NLopt (Debian's libnlopt-cxx-dev was not found, or
// -DOCTANE_WITH_NLOPT=OFF): the same interface, and a solver that refuses to be made with a
// message saying so. Everything else of octane builds and runs as usual.
#include <string>
#include <vector>

#include "nlopt_algorithms.hpp"
#include "octane/core/error.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"

namespace octane::solvers {
namespace {

constexpr const char* kUnavailable =
    "NLopt is not available in this build of octane (install libnlopt-cxx-dev and configure "
    "again, with -DOCTANE_WITH_NLOPT=ON)";

}  // namespace

bool nloptAvailable() noexcept { return false; }

std::vector<std::string> nloptAlgorithmNames() { return {}; }

namespace nlopt_detail {
void checkAlgorithmName(const NloptSettings&) {}
}  // namespace nlopt_detail

NloptSolver::NloptSolver(const NloptSettings& settings) : NlpSolver("nlopt"), settings_(settings) {
  settings_.validate();
  throw Error(std::string("NloptSolver: ") + kUnavailable);
}

void NloptSolver::doSolve(NlpProblem&, NlpResult&) {
  throw Error(std::string("NloptSolver: ") + kUnavailable);
}

}  // namespace octane::solvers
