#pragma once
/// @file
/// The one exception type of octane and the argument checks that raise it.
///
/// Every check names what it checked ("model 'cart-pole' input u"), what was expected and what it
/// got, so that a bad argument, file or key is found from the message alone.

#include <stdexcept>
#include <string>
#include <string_view>

#include "octane/core/types.hpp"

namespace octane {

/// Raised for bad input (dimension mismatch, non-finite values, out-of-range settings, bad files).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A number as every octane message prints it: printf's %g (six significant digits, so 1e-09
/// and 0.001 rather than to_string's 0.000000), "inf", "-inf" and "nan" spelled out.
std::string formatNumber(double value);

/// Throws octane::Error unless v has size n: "<what>: expected size n, got m".
void requireSize(std::string_view what, Eigen::Index got, Eigen::Index expected);
/// Throws octane::Error unless m is rows x cols.
void requireShape(std::string_view what, const MatrixCRef& m, Eigen::Index rows, Eigen::Index cols);
/// Throws octane::Error naming the first non-finite entry of m (a vector or a matrix).
void requireFinite(std::string_view what, const MatrixCRef& m);
/// Throws octane::Error unless value > 0 (and finite).
void requirePositive(std::string_view what, double value);

}  // namespace octane
