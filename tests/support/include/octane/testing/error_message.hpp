#pragma once
/// @file
/// The message of the octane::Error that a call raises, for tests that check what an error says.

#include <functional>
#include <string>

#include "octane/core/error.hpp"

namespace octane::testing {

/// Runs fn and returns the what() of the octane::Error it throws, or "" if it throws none.
inline std::string messageOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const octane::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace octane::testing
