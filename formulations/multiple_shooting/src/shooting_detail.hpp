#pragma once
// Private to formulations/multiple_shooting: the helpers its translation units share.
#include <chrono>

#include "octane/core/constraint.hpp"

namespace octane::formulations::shooting_detail {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

inline bool isBoundTerm(const ConstraintTerm& c) {
  return c.kind() == ConstraintKind::StateBounds || c.kind() == ConstraintKind::InputBounds;
}

}  // namespace octane::formulations::shooting_detail
