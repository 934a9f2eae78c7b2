#pragma once
// Private to the NLopt adapter: the part of NloptSettings::validate() that needs NLopt's list of
// algorithms (nlopt_solver.cpp; nlopt_unavailable.cpp in a build without NLopt accepts any name:
// its solver refuses to be made).
#include "octane/solvers/nlopt/nlopt_solver.hpp"

namespace octane::solvers::nlopt_detail {

/// Throws octane::Error naming an algorithm_name NLopt does not know, with NLopt's list.
void checkAlgorithmName(const NloptSettings& settings);

}  // namespace octane::solvers::nlopt_detail
