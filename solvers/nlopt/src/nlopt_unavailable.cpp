// octane::nlopt in a build without NLopt (Debian's libnlopt-cxx-dev was not found, or
// -DOCTANE_WITH_NLOPT=OFF): the same interface, and a solver that refuses to be made with a
// message saying so. Everything else of octane builds and runs as usual.
#include <string>
#include <vector>

#include "nlopt_algorithms.hpp"
#include "octane/core/unavailable.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"

namespace octane::solvers {
namespace {

constexpr OptionalLibrary kNlopt{"NLopt", "libnlopt-cxx-dev", "OCTANE_WITH_NLOPT"};

}  // namespace

bool nloptAvailable() noexcept { return false; }

std::vector<std::string> nloptAlgorithmNames() { return {}; }

namespace nlopt_detail {
void checkAlgorithmName(const NloptSettings&) {}
}  // namespace nlopt_detail

NloptSolver::NloptSolver(const NloptSettings& settings) : NlpSolver("nlopt"), settings_(settings) {
  settings_.validate();
  throwUnavailable("NloptSolver", kNlopt);
}

void NloptSolver::doSolve(NlpProblem&, NlpResult&) { throwUnavailable("NloptSolver", kNlopt); }

}  // namespace octane::solvers
