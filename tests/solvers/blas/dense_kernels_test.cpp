// The OpenBLAS kernels (solvers/blas) against Eigen on the Riccati recursion's shapes: whole
// matrices and blocks with an outer stride, the strictly upper parts left alone, the Cholesky
// failure index, named size errors, no allocation.
#include "octane/solvers/blas/dense_kernels.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include <Eigen/Cholesky>

#include "octane/testing/allocation_counter.hpp"
#include "octane/testing/error_message.hpp"

namespace {

using octane::Matrix;
namespace blas = octane::solvers::blas;
using octane::testing::messageOf;

Matrix spd(int n, unsigned seed) {
  std::srand(seed);
  const Matrix X = Matrix::Random(n + 3, n);
  return X.transpose() * X + Matrix::Identity(n, n);
}

TEST(BlasKernels, LowerTransposedTimesOnABlockOfAFactor) {
  // L is the bottom-right 40x40 block of a 60x60 matrix (outer stride 60), as in the recursion;
  // its strictly upper part holds garbage that must not be read.
  Matrix host = Matrix::Random(60, 60);
  const Matrix L = host.bottomRightCorner(40, 40).triangularView<Eigen::Lower>();
  const Matrix B0 = Matrix::Random(40, 60);
  Matrix B = B0;
  blas::lowerTransposedTimes(host.bottomRightCorner(40, 40), B);
  EXPECT_LT((B - L.transpose() * B0).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(BlasKernels, AddTransposedSquareWritesTheLowerTriangleOnly) {
  const Matrix A = Matrix::Random(40, 60);
  const Matrix C0 = Matrix::Random(60, 60);
  Matrix C = C0;
  blas::addTransposedSquareLower(A, C);
  const Matrix expected = C0 + A.transpose() * A;
  for (int j = 0; j < 60; ++j) {
    for (int i = 0; i < 60; ++i) {
      if (i >= j) {
        EXPECT_NEAR(C(i, j), expected(i, j), 1e-12) << i << "," << j;
      } else {
        EXPECT_EQ(C(i, j), C0(i, j)) << i << "," << j;
      }
    }
  }
  // Into a block of a larger matrix.
  Matrix big = Matrix::Zero(70, 70);
  blas::addTransposedSquareLower(A, big.bottomRightCorner(60, 60));
  EXPECT_LT((big.bottomRightCorner(60, 60).triangularView<Eigen::Lower>().toDenseMatrix() -
             Matrix((A.transpose() * A).triangularView<Eigen::Lower>()))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_EQ(big.topRows(10).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BlasKernels, CholeskyMatchesEigenAndNamesTheFailingMinor) {
  const Matrix S = spd(60, 3);
  Matrix A = S;
  A.triangularView<Eigen::StrictlyUpper>().setConstant(7.0);  // not read, not written
  ASSERT_EQ(blas::choleskyLower(A), 0);
  const Matrix L = A.triangularView<Eigen::Lower>();
  EXPECT_LT((L * L.transpose() - S).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((L - Matrix(S.llt().matrixL())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(A(0, 1), 7.0);
  // Indefinite from the 21st column on: the first 20 columns are factored.
  Matrix B = spd(40, 4);
  B(20, 20) = -1e3;
  Matrix F = B;
  EXPECT_EQ(blas::choleskyLower(F), 21);
  const Matrix Luu = F.topLeftCorner(20, 20).triangularView<Eigen::Lower>();
  EXPECT_LT((Luu * Luu.transpose() - B.topLeftCorner(20, 20)).cwiseAbs().maxCoeff(), 1e-10);
  // Empty matrices are no-ops.
  Matrix empty(0, 0);
  EXPECT_EQ(blas::choleskyLower(empty), 0);
}

// The recursion splits at multiples of 4 down to blocks of at most 24 columns: orders around
// those splits, and a failing minor in every kind of block (first leaf, a later leaf, a trailing
// block).
TEST(BlasKernels, CholeskyOfEveryOrderAndFailingColumn) {
  for (int n : {1, 2, 5, 15, 16, 17, 20, 24, 25, 31, 33, 40, 48, 49, 59, 60, 61, 100}) {
    const Matrix S = spd(n, static_cast<unsigned>(n));
    Matrix A = S;
    ASSERT_EQ(blas::choleskyLower(A), 0) << "order " << n;
    const Matrix L = A.triangularView<Eigen::Lower>();
    EXPECT_LT((L - Matrix(S.llt().matrixL())).cwiseAbs().maxCoeff(), 1e-11) << "order " << n;
  }
  for (int j : {1, 2, 16, 17, 29, 33, 48, 60}) {
    Matrix B = spd(60, 5);
    B(j - 1, j - 1) = -1e4;
    Matrix F = B;
    EXPECT_EQ(blas::choleskyLower(F), j) << "failing column " << j;
    if (j > 1) {
      const Matrix Lf = F.topLeftCorner(j - 1, j - 1).triangularView<Eigen::Lower>();
      EXPECT_LT((Lf * Lf.transpose() - B.topLeftCorner(j - 1, j - 1)).cwiseAbs().maxCoeff(), 1e-9)
          << "failing column " << j;
    }
  }
}

TEST(BlasKernels, MultiplyAddIsAMatrixProduct) {
  const Matrix A = Matrix::Random(30, 20), B = Matrix::Random(20, 25);
  const Matrix C0 = Matrix::Random(30, 25);
  Matrix C = C0;
  blas::multiplyAdd(A, B, C);
  EXPECT_LT((C - C0 - A * B).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_FALSE(blas::kernelName().empty());
}

// The output-weight folding's shapes: Cz^T (W Cz) into a block of a larger matrix, and an empty
// inner dimension (no outputs) leaving C as it was.
TEST(BlasKernels, TransposedTimesAddOnABlock) {
  const Matrix A = Matrix::Random(12, 40), B = Matrix::Random(12, 20);
  Matrix big = Matrix::Random(60, 60);
  const Matrix big0 = big;
  blas::transposedTimesAdd(A, B, big.block(10, 30, 40, 20));
  EXPECT_LT((big.block(10, 30, 40, 20) - big0.block(10, 30, 40, 20) - A.transpose() * B)
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  big.block(10, 30, 40, 20) = big0.block(10, 30, 40, 20);
  EXPECT_EQ(big, big0);
  Matrix none_a(0, 40), none_b(0, 20), C = Matrix::Random(40, 20);
  const Matrix C0 = C;
  blas::transposedTimesAdd(none_a, none_b, C);
  EXPECT_EQ(C, C0);
}

TEST(BlasKernels, WrongSizesAreNamedErrors) {
  Matrix L = Matrix::Identity(4, 4), B = Matrix::Zero(5, 3), C = Matrix::Zero(3, 3);
  EXPECT_EQ(messageOf([&] { blas::lowerTransposedTimes(L, B); }),
            "blas::lowerTransposedTimes L: expected 5x5, got 4x4");
  Matrix C4 = Matrix::Zero(4, 4);
  EXPECT_EQ(messageOf([&] { blas::addTransposedSquareLower(B, C4); }),
            "blas::addTransposedSquareLower C: expected 3x3, got 4x4");
  Matrix R = Matrix::Zero(3, 4);
  EXPECT_EQ(messageOf([&] { blas::choleskyLower(R); }),
            "blas::choleskyLower A: expected 3x3, got 3x4");
  EXPECT_EQ(messageOf([&] { blas::multiplyAdd(L, B, C); }),
            "blas::multiplyAdd C: expected 4x3, got 3x3");
  EXPECT_EQ(messageOf([&] { blas::transposedTimesAdd(L, B, C); }),
            "blas::transposedTimesAdd B: expected 4x3, got 5x3");
  EXPECT_EQ(messageOf([&] { blas::transposedTimesAdd(B, B, C4); }),
            "blas::transposedTimesAdd C: expected 3x3, got 4x4");
}

TEST(BlasKernels, DoNotAllocate) {
  ASSERT_TRUE(octane::testing::allocationCountingWorks());
  const Matrix S = spd(60, 5), X = Matrix::Random(60, 60), M0 = Matrix::Random(40, 60);
  Matrix F = S, M = M0, W = S, C = Matrix::Zero(60, 60);
  blas::choleskyLower(F);  // OpenBLAS sets up its buffers on the first calls
  blas::multiplyAdd(X, X, C);
  octane::testing::AllocationCounter count;
  for (int r = 0; r < 3; ++r) {
    F = S;
    ASSERT_EQ(blas::choleskyLower(F), 0);
    M = M0;
    blas::lowerTransposedTimes(F.bottomRightCorner(40, 40), M);
    W = S;
    blas::addTransposedSquareLower(M, W);
    blas::multiplyAdd(X, X, C);
    blas::transposedTimesAdd(M0, M0, C);
  }
  EXPECT_EQ(count.allocations(), 0);
}

}  // namespace
