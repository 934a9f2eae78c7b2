// octane::sparse in a build without SuiteSparse (Debian's libsuitesparse-dev was not found, or
// -DOCTANE_WITH_SUITESPARSE=OFF): the same interface, and a factory and solvers that refuse to be
// made with a message saying so. The Riccati interior-point backend (solvers/qp) is unaffected.
#include "octane/core/unavailable.hpp"
#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"

namespace octane::solvers {
namespace {

constexpr OptionalLibrary kSuiteSparse{"SuiteSparse", "libsuitesparse-dev",
                                       "OCTANE_WITH_SUITESPARSE"};
constexpr const char* kWho = "sparse-KKT QP solver (sparse_kkt_ipm)";

}  // namespace

bool suiteSparseAvailable() noexcept { return false; }

struct SparseKktNewtonSolver::Impl {};

SparseKktNewtonSolver::SparseKktNewtonSolver(const LtvQpDimensions&, double, int) {
  throwUnavailable(kWho, kSuiteSparse);
}
SparseKktNewtonSolver::~SparseKktNewtonSolver() = default;
bool SparseKktNewtonSolver::factor(const LtvQp&, const NewtonSystem&) { return false; }
bool SparseKktNewtonSolver::solve(const LtvQp&, const NewtonSystem&, NewtonStep&) { return false; }
void SparseKktNewtonSolver::setRegularization(double, int) {}
long SparseKktNewtonSolver::dimension() const noexcept { return 0; }
long SparseKktNewtonSolver::nonzeros() const noexcept { return 0; }
long SparseKktNewtonSolver::factorNonzeros() const noexcept { return 0; }

// kkt_ throws before this body runs: no SparseKktIpmSolver exists in this build.
SparseKktIpmSolver::SparseKktIpmSolver(const LtvQpDimensions& dims, const QpSettings& settings)
    : LtvQpSolver(dims, settings),
      engine_(dims),
      kkt_(dims, settings.kkt_regularization, settings.refinement_steps) {}
void SparseKktIpmSolver::doSolve(const LtvQp&, QpResult&) { throwUnavailable(kWho, kSuiteSparse); }

LtvQpSolverFactory sparseKktIpmSolverFactory() { throwUnavailable(kWho, kSuiteSparse); }

}  // namespace octane::solvers
