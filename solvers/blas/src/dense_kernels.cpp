#include "octane/solvers/blas/dense_kernels.hpp"

#include <algorithm>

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

int choleskyLower(StridedRef A) {
  if (A.rows() != A.cols()) mismatch("choleskyLower A", A.rows(), A.cols(), A.rows(), A.rows());
  if (A.size() == 0) return 0;
  char uplo = 'L';
  blasint n = to(A.rows());
  blasint lda = ld(A.outerStride(), A.rows());
  blasint info = 0;
  BLASFUNC(dpotrf)(&uplo, &n, A.data(), &lda, &info);
  if (info < 0) throw Error("blas::choleskyLower: dpotrf rejected argument " + std::to_string(-info));
  return static_cast<int>(info);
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

std::string kernelName() { return openblas_get_corename(); }

}  // namespace octane::solvers::blas
