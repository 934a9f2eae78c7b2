#pragma once
/// @file
/// The registry of the shared conformance suite: every model, cost and constraint of octane is a
/// named case here and runs through the same checks (conformance_test.cpp):
///   (a) analytic derivatives against octane::checkDerivatives at every sample point,
///   (b) calc() and calcDiff() do not allocate once the workspace exists,
///   (c) wrong sizes and non-finite inputs raise octane::Error,
///   (d) calc() and calcDiff() agree on the value, and repeated evaluation is reproducible.
/// How to add a case is described at the top of registry.cpp.

#include <functional>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/dynamics.hpp"

namespace octane::conformance {

/// The object under test; the kind decides which calls and checks apply.
using Subject = std::variant<std::unique_ptr<ContinuousDynamics>, std::unique_ptr<DiscreteDynamics>,
                             std::unique_ptr<CostTerm>, std::unique_ptr<ConstraintTerm>>;

/// One point at which the object is evaluated.
struct SamplePoint {
  Vector x;
  Vector u;
  Vector p;      ///< dynamics only; empty: the model's default parameters
  Vector x_ref;  ///< costs only; empty: zero
  Vector u_ref;  ///< costs only; empty: zero
};

/// What a case's factory returns: the object and where to evaluate it.
struct Instance {
  Subject object;
  std::vector<SamplePoint> samples;
};

struct ConformanceCase {
  /// Test name: letters, digits and '_' only (GoogleTest parameter names).
  std::string name;
  /// Tolerance of the finite-difference comparison, justified where the case is registered.
  double tolerance = 1e-6;
  std::function<Instance()> make;
};

/// Every registered case, in registration order.
const std::vector<ConformanceCase>& conformanceCases();

/// An instance with `count` reproducible random sample points (x, u, references in [-scale,
/// scale]; model parameters within +-20 % of their defaults).
Instance withRandomSamples(Subject object, int count = 4, double scale = 2.0,
                           unsigned seed = 20261212u);

/// Sizes of a subject, for generating samples and bad inputs.
struct Dimensions {
  int nx = 0;
  int nu = 0;
  int np = 0;
};
Dimensions dimensionsOf(const Subject& object);
/// The case-insensitive kind: "continuous dynamics", "discrete dynamics", "cost", "constraint".
std::string kindOf(const Subject& object);

}  // namespace octane::conformance
