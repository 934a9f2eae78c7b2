// Linked against octane::nlopt of a build without NLopt (tests/solvers/build_without_adapter.sh):
// the adapter is there with its whole interface, says that NLopt is unavailable, validates its
// settings, and its solver refuses to be made with a message saying why.
#include "octane/solvers/nlopt/nlopt_solver.hpp"
#include "unavailable_check.hpp"

int main() {
  namespace sv = octane::solvers;
  octane::testing::UnavailableCheck c;
  c.check(!sv::nloptAvailable(), "nloptAvailable() is false");
  c.check(sv::nloptAlgorithmNames().empty(), "no algorithm names");
  sv::NloptSettings bad;
  bad.max_evaluations = 0;
  c.rejects("settings are still validated", "max_evaluations", [&] { bad.validate(); });
  c.refuses("the solver refuses to be made", "NLopt", [] { sv::NloptSolver solver; });
  return c.result();
}
