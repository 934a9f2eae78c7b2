#pragma once
/// @file
/// Linear time-invariant utilities: exact zero-order-hold discretisation of x' = A x + B u.

#include "octane/core/types.hpp"

namespace octane {

/// Exact discretisation over dt with the input held: Ad = exp(A dt), Bd = int_0^dt exp(A s) ds B,
/// from the exponential of the augmented matrix [[A, B], [0, 0]] dt.
void zeroOrderHold(const MatrixCRef& A, const MatrixCRef& B, double dt, MatrixRef Ad, MatrixRef Bd);

}  // namespace octane
