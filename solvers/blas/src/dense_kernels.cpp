#include "octane/solvers/blas/dense_kernels.hpp"

#include <algorithm>
#include <cstddef>

#include <cblas.h>
#include <f77blas.h>

#include "octane/core/error.hpp"

namespace octane::solvers::blas {
namespace {

[[noreturn]] void mismatch(const char* what, Eigen::Index rows, Eigen::Index cols,
                           Eigen::Index expected_rows, Eigen::Index expected_cols) {
  throw Error(std::string("blas::") + what + ": expected " + std::to_string(expected_rows) + "x" +
              std::to_string(expected_cols) + ", got " + std::to_string(rows) + "x" +
              std::to_string(cols));
}

blasint to(Eigen::Index n) { return static_cast<blasint>(n); }
// BLAS requires a leading dimension >= 1 even for empty matrices.
blasint ld(Eigen::Index stride, Eigen::Index rows) {
  return static_cast<blasint>(std::max<Eigen::Index>({stride, rows, 1}));
}

}  // namespace

void lowerTransposedTimes(const StridedCRef& L, StridedRef B) {
  if (L.rows() != L.cols() || L.rows() != B.rows()) {
    mismatch("lowerTransposedTimes L", L.rows(), L.cols(), B.rows(), B.rows());
  }
  if (B.size() == 0) return;
  cblas_dtrmm(CblasColMajor, CblasLeft, CblasLower, CblasTrans, CblasNonUnit, to(B.rows()),
              to(B.cols()), 1.0, L.data(), ld(L.outerStride(), L.rows()), B.data(),
              ld(B.outerStride(), B.rows()));
}

void addTransposedSquareLower(const StridedCRef& A, StridedRef C) {
  if (C.rows() != A.cols() || C.cols() != A.cols()) {
    mismatch("addTransposedSquareLower C", C.rows(), C.cols(), A.cols(), A.cols());
  }
  if (C.size() == 0) return;
  cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, to(C.rows()), to(A.rows()), 1.0, A.data(),
              ld(A.outerStride(), A.rows()), 1.0, C.data(), ld(C.outerStride(), C.rows()));
}

namespace {

// Up to this order a block is factored by OpenBLAS' unblocked dpotf2 (below it, the recursion's
// calls cost more than they save).
constexpr blasint kCholeskyLeaf = 24;

// LAPACK's recursive Cholesky (dpotrf2: factor A11, A21 := A21 L11^-T by dtrsm, A22 -= A21
// A21^T by dsyrk, factor A22), stopped at leaves of kCholeskyLeaf columns. At the orders of a
// Riccati recursion's stage matrices (20-100) this runs its flops in the level-3 kernels, where
// OpenBLAS' dpotrf spends most of its time in the unblocked code (docs/qp.md has the timings).
// Returns LAPACK's info: 0, or the 1-based order of the first non-positive leading minor (the
// columns before it are factored).
blasint choleskyRecursive(double* a, blasint n, blasint lda) {
  blasint info = 0;
  if (n <= kCholeskyLeaf) {
    char uplo = 'L';
    BLASFUNC(dpotf2)(&uplo, &n, a, &lda, &info);
    if (info < 0) {
      throw Error("blas::choleskyLower: dpotf2 rejected argument " + std::to_string(-info));
    }
    return info;
  }
  // The first block's order is a multiple of 4 (the kernels' register blocking).
  blasint n1 = (n / 2 + 3) / 4 * 4;
  if (n1 >= n) n1 = n / 2;
  const blasint n2 = n - n1;
  info = choleskyRecursive(a, n1, lda);
  if (info != 0) return info;
  double* a21 = a + n1;
  double* a22 = a + n1 + static_cast<std::ptrdiff_t>(n1) * lda;
  cblas_dtrsm(CblasColMajor, CblasRight, CblasLower, CblasTrans, CblasNonUnit, n2, n1, 1.0, a, lda,
              a21, lda);
  cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, n2, n1, -1.0, a21, lda, 1.0, a22, lda);
  info = choleskyRecursive(a22, n2, lda);
  return info == 0 ? 0 : info + n1;
}

}  // namespace

int choleskyLower(StridedRef A) {
  if (A.rows() != A.cols()) mismatch("choleskyLower A", A.rows(), A.cols(), A.rows(), A.rows());
  if (A.size() == 0) return 0;
  return static_cast<int>(choleskyRecursive(A.data(), to(A.rows()), ld(A.outerStride(), A.rows())));
}

void multiplyAdd(const StridedCRef& A, const StridedCRef& B, StridedRef C) {
  if (A.cols() != B.rows() || C.rows() != A.rows() || C.cols() != B.cols()) {
    mismatch("multiplyAdd C", C.rows(), C.cols(), A.rows(), B.cols());
  }
  if (C.size() == 0) return;
  cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, to(C.rows()), to(C.cols()), to(A.cols()),
              1.0, A.data(), ld(A.outerStride(), A.rows()), B.data(), ld(B.outerStride(), B.rows()),
              1.0, C.data(), ld(C.outerStride(), C.rows()));
}

void transposedTimesAdd(const StridedCRef& A, const StridedCRef& B, StridedRef C) {
  if (A.rows() != B.rows()) {
    mismatch("transposedTimesAdd B", B.rows(), B.cols(), A.rows(), B.cols());
  }
  if (C.rows() != A.cols() || C.cols() != B.cols()) {
    mismatch("transposedTimesAdd C", C.rows(), C.cols(), A.cols(), B.cols());
  }
  if (C.size() == 0 || A.rows() == 0) return;
  cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, to(C.rows()), to(C.cols()), to(A.rows()),
              1.0, A.data(), ld(A.outerStride(), A.rows()), B.data(), ld(B.outerStride(), B.rows()),
              1.0, C.data(), ld(C.outerStride(), C.rows()));
}

std::string kernelName() { return openblas_get_corename(); }

}  // namespace octane::solvers::blas
