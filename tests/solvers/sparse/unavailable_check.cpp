// Linked against octane::sparse of a build without SuiteSparse
// (tests/solvers/build_without_adapter.sh): the adapter is there with its whole interface, says
// that SuiteSparse is unavailable, and its factory and solvers refuse to be made with a message
// saying why; the Riccati interior-point backend (solvers/qp) is unaffected.
#include "octane/solvers/qp/riccati_ipm.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"
#include "unavailable_check.hpp"

int main() {
  namespace sv = octane::solvers;
  octane::testing::UnavailableCheck c;
  c.check(!sv::suiteSparseAvailable(), "suiteSparseAvailable() is false");
  const sv::LtvQpDimensions dims{.N = 3, .nx = 2, .nu = 1};
  c.refuses("the factory refuses to be made", "SuiteSparse",
            [] { (void)sv::sparseKktIpmSolverFactory(); });
  c.refuses("the solver refuses to be made", "SuiteSparse",
            [&] { sv::SparseKktIpmSolver solver(dims); });
  c.refuses("the Newton step solver refuses to be made", "SuiteSparse",
            [&] { sv::SparseKktNewtonSolver kkt(dims, 1e-9, 1); });
  c.check(sv::riccatiIpmSolverFactory()(dims, {})->name() == "riccati_ipm",
          "the Riccati backend is still made");
  return c.result();
}
