#include "octane/solvers/sparse/sparse_kkt_ipm.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "octane/core/error.hpp"

namespace octane::solvers {

using Index = Eigen::Index;

struct SparseKktNewtonSolver::Impl {
  LtvQpDimensions d;
  double delta = 0.0;
  int refinement = 0;
  Index n = 0, blk = 0;
  cholmod_common common{};
  cholmod_sparse* K = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense* B = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
  std::vector<Index> pos;  // value slot of each emitted entry, in visit order
  Vector sign;             // +1 primal rows, -1 dual rows (regularisation)
  Vector b, z, r, kz;

  // Variable order, stage by stage: [u_k, nu_k, pi_k, x_{k+1}].
  Index offU(int k) const { return k * blk; }
  Index offNu(int k) const { return k * blk + d.nu; }
  Index offPi(int k) const { return k * blk + d.nu + d.ne; }
  Index offX(int k) const { return (k - 1) * blk + d.nu + d.ne + d.nx; }  // k >= 1

  // Emits every entry of the upper triangle of the regularised KKT matrix in a fixed order;
  // sys == nullptr emits the pattern (values 0).
  template <typename Emit>
  void visit(const LtvQp* qp, const NewtonSystem* sys, Emit&& emit) const {
    // A diagonal block's entries (i, i) get dg[i] added when dg is given (NewtonSystem's dxx, duu).
    auto block = [&](Index r0, Index c0, const Matrix* M, Index rows, Index cols, double scale,
                     bool diagonal, const double* dg = nullptr) {
      for (Index j = 0; j < cols; ++j) {
        for (Index i = 0; i < (diagonal ? j + 1 : rows); ++i) {
          double v = M != nullptr ? scale * (*M)(i, j) : 0.0;
          if (dg != nullptr && i == j) v += dg[i];
          const Index gi = r0 + i, gj = c0 + j;
          emit(std::min(gi, gj), std::max(gi, gj), v);
        }
      }
    };
    const bool values = sys != nullptr;
    for (int k = 0; k < d.N; ++k) {
      const LtvQpStage* s = values ? &qp->stage(k) : nullptr;
      const std::size_t kk = static_cast<std::size_t>(k);
      block(offU(k), offU(k), values ? &sys->Huu[kk] : nullptr, d.nu, d.nu, 1.0, true,
            values ? sys->duu.col(k).data() : nullptr);
      if (k > 0) {
        block(offX(k), offX(k), values ? &sys->Hxx[kk] : nullptr, d.nx, d.nx, 1.0, true,
              values ? sys->dxx.col(k).data() : nullptr);
        block(offU(k), offX(k), values ? &sys->Hux[kk] : nullptr, d.nu, d.nx, 1.0, false);
        block(offPi(k), offX(k), values ? &s->A : nullptr, d.nx, d.nx, 1.0, false);
        block(offNu(k), offX(k), values ? &s->E : nullptr, d.ne, d.nx, 1.0, false);
      }
      block(offPi(k), offU(k), values ? &s->B : nullptr, d.nx, d.nu, 1.0, false);
      block(offNu(k), offU(k), values ? &s->F : nullptr, d.ne, d.nu, 1.0, false);
      for (Index i = 0; i < d.nx; ++i) emit(offPi(k) + i, offX(k + 1) + i, -1.0);
    }
    block(offX(d.N), offX(d.N), values ? &sys->Hxx[static_cast<std::size_t>(d.N)] : nullptr, d.nx,
          d.nx, 1.0, true, values ? sys->dxx.col(d.N).data() : nullptr);
    for (Index i = 0; i < n; ++i) emit(i, i, delta * sign[i]);
  }

  void multiplyUnregularized(const Vector& in, Vector& out) const {
    const auto* p = static_cast<const int*>(K->p);
    const auto* ri = static_cast<const int*>(K->i);
    const auto* x = static_cast<const double*>(K->x);
    out.setZero();
    for (Index j = 0; j < n; ++j) {
      for (int t = p[j]; t < p[j + 1]; ++t) {
        const Index i = ri[t];
        out[i] += x[t] * in[j];
        if (i != j) out[j] += x[t] * in[i];
      }
    }
    out -= delta * sign.cwiseProduct(in);
  }

  bool solveRegularized(const Vector& rhs, Vector& sol) {
    Eigen::Map<Vector>(static_cast<double*>(B->x), n) = rhs;
    if (!cholmod_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &common)) return false;
    sol = Eigen::Map<const Vector>(static_cast<const double*>(X->x), n);
    return sol.allFinite();
  }
};

SparseKktNewtonSolver::SparseKktNewtonSolver(const LtvQpDimensions& dims, double regularization,
                                             int refinement_steps)
    : impl_(std::make_unique<Impl>()) {
  dims.validate();
  Impl& m = *impl_;
  m.d = dims;
  setRegularization(regularization, refinement_steps);
  m.blk = dims.nu + dims.ne + 2 * dims.nx;
  m.n = dims.N * m.blk;
  m.sign = Vector::Ones(m.n);
  for (int k = 0; k < dims.N; ++k) {
    m.sign.segment(m.offNu(k), dims.ne + dims.nx).setConstant(-1.0);
  }
  m.b = Vector::Zero(m.n);
  m.z = Vector::Zero(m.n);
  m.r = Vector::Zero(m.n);
  m.kz = Vector::Zero(m.n);

  // Pattern: collect the entries, sort them by column then row, merge duplicates.
  std::vector<std::pair<Index, Index>> entries;  // (col, row)
  m.visit(nullptr, nullptr, [&](Index i, Index j, double) { entries.emplace_back(j, i); });
  std::vector<std::pair<Index, Index>> unique = entries;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());

  cholmod_start(&m.common);
  m.common.supernodal = CHOLMOD_SIMPLICIAL;  // LDL^T of an indefinite (quasi-definite) matrix
  m.common.final_ll = 0;
  m.common.nmethods = 1;
  m.common.method[0].ordering = CHOLMOD_AMD;
  m.common.print = 0;
  m.K = cholmod_allocate_sparse(static_cast<size_t>(m.n), static_cast<size_t>(m.n), unique.size(),
                                1, 1, 1, CHOLMOD_REAL, &m.common);
  if (m.K == nullptr)
    throw Error("SparseKktNewtonSolver: CHOLMOD could not allocate the KKT matrix");
  auto* p = static_cast<int*>(m.K->p);
  auto* ri = static_cast<int*>(m.K->i);
  std::fill(p, p + m.n + 1, 0);
  for (std::size_t t = 0; t < unique.size(); ++t) {
    ++p[unique[t].first + 1];
    ri[t] = static_cast<int>(unique[t].second);
  }
  for (Index j = 0; j < m.n; ++j) p[j + 1] += p[j];
  m.pos.resize(entries.size());
  for (std::size_t t = 0; t < entries.size(); ++t) {
    const auto [col, row] = entries[t];
    const int* first = ri + p[col];
    const int* last = ri + p[col + 1];
    m.pos[t] = std::lower_bound(first, last, static_cast<int>(row)) - ri;
  }
  std::fill(static_cast<double*>(m.K->x), static_cast<double*>(m.K->x) + unique.size(), 1.0);
  m.L = cholmod_analyze(m.K, &m.common);
  m.B = cholmod_allocate_dense(static_cast<size_t>(m.n), 1, static_cast<size_t>(m.n), CHOLMOD_REAL,
                               &m.common);
  if (m.L == nullptr || m.B == nullptr || m.common.status < CHOLMOD_OK) {
    throw Error("SparseKktNewtonSolver: CHOLMOD symbolic analysis failed (status " +
                std::to_string(m.common.status) + ")");
  }
}

SparseKktNewtonSolver::~SparseKktNewtonSolver() {
  Impl& m = *impl_;
  cholmod_free_dense(&m.B, &m.common);
  cholmod_free_dense(&m.X, &m.common);
  cholmod_free_dense(&m.Y, &m.common);
  cholmod_free_dense(&m.E, &m.common);
  cholmod_free_factor(&m.L, &m.common);
  cholmod_free_sparse(&m.K, &m.common);
  cholmod_finish(&m.common);
}

void SparseKktNewtonSolver::setRegularization(double regularization, int refinement_steps) {
  if (!(regularization > 0.0) || !std::isfinite(regularization)) {
    throw Error(
        "SparseKktNewtonSolver regularization: expected a finite value > 0 (the KKT "
        "matrix must be quasi-definite), got " +
        formatNumber(regularization));
  }
  if (refinement_steps < 0) {
    throw Error("SparseKktNewtonSolver refinement_steps: expected >= 0, got " +
                std::to_string(refinement_steps));
  }
  impl_->delta = regularization;
  impl_->refinement = refinement_steps;
}

long SparseKktNewtonSolver::dimension() const noexcept { return static_cast<long>(impl_->n); }

long SparseKktNewtonSolver::nonzeros() const noexcept {
  return static_cast<long>(static_cast<const int*>(impl_->K->p)[impl_->n]);
}

long SparseKktNewtonSolver::factorNonzeros() const noexcept {
  const cholmod_factor* L = impl_->L;
  if (L == nullptr || !L->is_super) {
    if (L == nullptr || L->nz == nullptr) return 0;
    const int* nz = static_cast<const int*>(L->nz);
    long total = 0;
    for (size_t j = 0; j < L->n; ++j) total += nz[j];
    return total;
  }
  return 0;
}

bool SparseKktNewtonSolver::factor(const LtvQp& qp, const NewtonSystem& sys) {
  Impl& m = *impl_;
  auto* x = static_cast<double*>(m.K->x);
  std::fill(x, x + nonzeros(), 0.0);
  std::size_t t = 0;
  m.visit(&qp, &sys, [&](Index, Index, double v) { x[m.pos[t++]] += v; });
  if (!cholmod_factorize(m.K, m.L, &m.common)) return false;
  return m.common.status == CHOLMOD_OK && m.L->minor == m.L->n;
}

bool SparseKktNewtonSolver::solve(const LtvQp&, const NewtonSystem& sys, NewtonStep& step) {
  Impl& m = *impl_;
  const LtvQpDimensions& d = m.d;
  for (int k = 0; k < d.N; ++k) {
    m.b.segment(m.offU(k), d.nu) = -sys.gu.col(k);
    m.b.segment(m.offNu(k), d.ne) = sys.f.col(k);
    m.b.segment(m.offPi(k), d.nx) = -sys.c.col(k);
    m.b.segment(m.offX(k + 1), d.nx) = -sys.gx.col(k + 1);
  }
  if (!m.solveRegularized(m.b, m.z)) return false;
  for (int it = 0; it < m.refinement; ++it) {
    m.multiplyUnregularized(m.z, m.kz);
    m.r = m.b - m.kz;
    if (!m.solveRegularized(m.r, m.kz)) return false;
    m.z += m.kz;
  }
  step.dx.col(0).setZero();
  for (int k = 0; k < d.N; ++k) {
    step.du.col(k) = m.z.segment(m.offU(k), d.nu);
    step.dnu.col(k) = m.z.segment(m.offNu(k), d.ne);
    step.dpi.col(k) = m.z.segment(m.offPi(k), d.nx);
    step.dx.col(k + 1) = m.z.segment(m.offX(k + 1), d.nx);
  }
  return true;
}

SparseKktIpmSolver::SparseKktIpmSolver(const LtvQpDimensions& dims, const QpSettings& settings)
    : LtvQpSolver(dims, settings),
      engine_(dims),
      kkt_(dims, settings.kkt_regularization, settings.refinement_steps) {}

void SparseKktIpmSolver::doSolve(const LtvQp& qp, QpResult& result) {
  const QpSettings& s = settings();
  kkt_.setRegularization(s.kkt_regularization, s.refinement_steps);
  engine_.solve(qp, s, kkt_, result);
}

bool suiteSparseAvailable() noexcept { return true; }

LtvQpSolverFactory sparseKktIpmSolverFactory() {
  return
      [](const LtvQpDimensions& dims, const QpSettings& settings) -> std::unique_ptr<LtvQpSolver> {
        return std::make_unique<SparseKktIpmSolver>(dims, settings);
      };
}

}  // namespace octane::solvers
