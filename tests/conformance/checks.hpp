#pragma once
/// @file
/// The checks of the conformance suite, as functions returning an assertion result, so that the
/// suite's own tests can show that each check fails on a deliberately broken object.

#include <gtest/gtest.h>

#include "registry.hpp"

namespace octane::conformance {

/// (a) Analytic derivatives agree with octane::checkDerivatives at the sample within tolerance.
::testing::AssertionResult derivativesMatch(const Subject& object, const SamplePoint& sample,
                                            double tolerance);
/// (b) calc() and calcDiff() do not allocate once the workspace exists.
::testing::AssertionResult evaluationDoesNotAllocate(const Subject& object,
                                                     const SamplePoint& sample);
/// (c) Every argument of the wrong size raises octane::Error, from calc() and calcDiff().
::testing::AssertionResult rejectsWrongSizes(const Subject& object, const SamplePoint& sample);
/// (c) NaN or infinity in any argument raises octane::Error, from calc() and calcDiff().
::testing::AssertionResult rejectsNonFinite(const Subject& object, const SamplePoint& sample);
/// (d) calc() and calcDiff() give the same value (to rounding), and evaluating again, in either
/// order and after the workspace was used at `other` (another admissible sample), reproduces it
/// exactly.
::testing::AssertionResult valuesAgree(const Subject& object, const SamplePoint& sample,
                                       const SamplePoint& other);

}  // namespace octane::conformance
