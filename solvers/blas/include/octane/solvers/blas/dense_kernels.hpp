#pragma once
/// @file
/// Dense BLAS and LAPACK kernels through OpenBLAS, on Eigen matrices and blocks of them (any
/// outer stride, column-major): what the Riccati recursion of the structured QP spends its time
/// in (octane/solvers/qp/riccati_ipm.hpp). No allocation; sizes are checked (octane::Error names
/// the argument and both sizes).

#include <string>

#include <Eigen/Core>

#include "octane/core/types.hpp"

namespace octane::solvers::blas {

/// A column-major matrix or a block of one.
using StridedRef = Eigen::Ref<Matrix, 0, Eigen::OuterStride<>>;
using StridedCRef = Eigen::Ref<const Matrix, 0, Eigen::OuterStride<>>;

/// B := L^T B, L square and lower triangular (its strictly upper part is not read): dtrmm.
void lowerTransposedTimes(const StridedCRef& L, StridedRef B);

/// The lower triangle of C += A^T A (its strictly upper part is left alone): dsyrk.
void addTransposedSquareLower(const StridedCRef& A, StridedRef C);

/// Cholesky factorisation in place of the symmetric matrix whose lower triangle A holds,
/// A = L L^T with L in the lower triangle (the strictly upper part is left alone): LAPACK's
/// recursive algorithm on dtrsm and dsyrk, with OpenBLAS' dpotf2 on blocks of up to 24 columns.
/// Returns 0 on success, else j >= 1: the leading minor of order j is not positive definite
/// (columns 0..j-2 are factored). A NaN entry may pass unnoticed and give a NaN factor.
int choleskyLower(StridedRef A);

/// C += A B: dgemm (OpenBLAS' own matrix product, the reference rate for these kernels).
void multiplyAdd(const StridedCRef& A, const StridedCRef& B, StridedRef C);

/// C += A^T B: dgemm (the folding of an output weight into a stage cost, Cz^T (W Cz)).
void transposedTimesAdd(const StridedCRef& A, const StridedCRef& B, StridedRef C);

/// The kernel set OpenBLAS chose for this CPU ("Haswell", "SkylakeX", "Zen", ...).
std::string kernelName();

}  // namespace octane::solvers::blas
