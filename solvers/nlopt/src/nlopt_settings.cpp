// NloptSettings::validate(): the ranges of the fields, the same with or without NLopt; the
// algorithm name is checked against NLopt's list where the adapter has NLopt.
#include <cmath>
#include <sstream>
#include <string>

#include "nlopt_algorithms.hpp"
#include "octane/core/error.hpp"
#include "octane/solvers/nlopt/nlopt_solver.hpp"

namespace octane::solvers {

void NloptSettings::validate() const {
  auto fail = [](const std::string& field, const std::string& expected, double got) {
    std::ostringstream os;
    os << "NloptSettings." << field << ": expected " << expected << ", got " << got;
    throw Error(os.str());
  };
  if (!(relative_x_tolerance >= 0.0))
    fail("relative_x_tolerance", "a number >= 0", relative_x_tolerance);
  if (!(relative_f_tolerance >= 0.0))
    fail("relative_f_tolerance", "a number >= 0", relative_f_tolerance);
  requirePositive("NloptSettings.constraint_tolerance", constraint_tolerance);
  requirePositive("NloptSettings.feasibility_tolerance", feasibility_tolerance);
  requirePositive("NloptSettings.active_tolerance", active_tolerance);
  if (max_evaluations < 1) fail("max_evaluations", "an integer >= 1", max_evaluations);
  if (!(max_time >= 0.0) || !std::isfinite(max_time))
    fail("max_time", "a finite number >= 0", max_time);
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step)) {
    fail("initial_step", "a finite number >= 0", initial_step);
  }
  if (!(absolute_x_tolerance >= 0.0))
    fail("absolute_x_tolerance", "a number >= 0", absolute_x_tolerance);
  if (!(absolute_f_tolerance >= 0.0))
    fail("absolute_f_tolerance", "a number >= 0", absolute_f_tolerance);
  if (std::isnan(stop_value)) fail("stop_value", "a number (or -inf)", stop_value);
  nlopt_detail::checkAlgorithmName(*this);  // names an unknown algorithm
}

}  // namespace octane::solvers
