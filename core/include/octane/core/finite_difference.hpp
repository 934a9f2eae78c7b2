#pragma once
/// @file
/// The one finite-difference derivative checker of octane. Every model, cost and constraint runs
/// through it (tests/conformance). Central differences with a relative step; the comparison is
/// mixed absolute/relative: |analytic - numeric| <= tol * max(1, |numeric|).

#include <string>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/dynamics.hpp"
#include "octane/core/integrator.hpp"

namespace octane {

struct FiniteDifferenceSettings {
  double relative_step = 1e-6;  ///< h_i = relative_step * max(1, |z_i|)
  double tolerance = 1e-5;      ///< mixed absolute/relative tolerance
  void validate() const;
};

struct DerivativeCheck {
  bool passed = true;
  double max_error = 0.0;  ///< largest |analytic - numeric| / max(1, |numeric|)
  std::string worst;       ///< which entry, e.g. "fx(2,3): analytic 1.0, numeric 0.5"
};

/// Checks fx, fu (and fp when np > 0) against central differences of calc().
DerivativeCheck checkDerivatives(const ContinuousDynamics& model, const VectorCRef& x,
                                 const VectorCRef& u, const VectorCRef& p,
                                 const FiniteDifferenceSettings& settings = {});
DerivativeCheck checkDerivatives(const DiscreteDynamics& model, const VectorCRef& x,
                                 const VectorCRef& u, const VectorCRef& p,
                                 const FiniteDifferenceSettings& settings = {});
/// Checks lx, lu against differences of the value and lxx, luu, lux against differences of the
/// gradient. For a term whose Hessian is an approximation (CostTerm::exactHessian() false) the
/// gradient is still checked against differences, and the Hessian against the approximation's
/// definition: for a ResidualCost, r_x and r_u against differences of the residual and
/// lxx, luu, lux against r_x^T W r_x, r_u^T W r_u, r_u^T W r_x.
DerivativeCheck checkDerivatives(const CostTerm& cost, const VectorCRef& x, const VectorCRef& u,
                                 const VectorCRef& x_ref, const VectorCRef& u_ref,
                                 const FiniteDifferenceSettings& settings = {});
/// Checks gx, gu against central differences of calc().
DerivativeCheck checkDerivatives(const ConstraintTerm& constraint, const VectorCRef& x,
                                 const VectorCRef& u,
                                 const FiniteDifferenceSettings& settings = {});

/// Central differences of an integrator's flow Phi(x, p) = x(t1) from x(t0) = x with parameters
/// p: column j is (Phi(z + h_j e_j) - Phi(z - h_j e_j)) / (2 h_j) over z = (x, p), with
/// h_j = relative_step * max(1, |z_j|); nx x (nx + np), to compare with (S_x, S_p) of
/// Integrator::integrateWithSensitivities. For an adaptive integrator choose the step so that its
/// tolerance over the step (rounding) and the step squared (truncation) are both small: with
/// rtol 1e-12, 1e-4. Allocates; throws octane::Error on sizes or a non-positive step.
Matrix flowDifferences(Integrator& integrator, double t0, double t1, const VectorCRef& x,
                       const VectorCRef& p, double relative_step);

/// Largest column-relative difference of two matrices of one size:
/// max_j max_i |A_ij - B_ij| / max(1, max_i |B_ij|) (B the reference).
double columnRelativeDifference(const MatrixCRef& A, const MatrixCRef& B);

}  // namespace octane
