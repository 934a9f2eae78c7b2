#pragma once
/// @file
/// The COPS 3.0 validation problems as ready-made optimal control problems on N equal intervals
/// of the scaled time tau in [0, 1] (free final time T by time scaling), with COPS's initial
/// estimates and published optima. Used by the multiple-shooting tests and examples:
/// @code
///   auto problem = octane::models::goddardRocketProblem(200);
///   // transcribe problem.ocp with free final time in [min_final_time, max_final_time],
///   // fix x_0 = problem.x0, start from (X_guess, U_guess, T_guess); then
///   // problem.reportedValue(objective, T) is comparable with problem.published_value.
/// @endcode

#include <memory>
#include <string>

#include "octane/core/cost.hpp"
#include "octane/core/problem.hpp"

namespace octane::models {

/// c^T x: a linear state cost (the Goddard rocket maximises the final height with c = -e_h).
class LinearStateCost final : public CostTerm {
 public:
  LinearStateCost(std::string name, const VectorCRef& c, int nu);
  bool dependsOnInput() const override { return false; }
  bool isQuadratic() const override { return true; }  ///< degree 1: a zero Hessian

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
              const VectorCRef& u_ref, CostData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& x_ref,
                  const VectorCRef& u_ref, CostData& d) const override;

 private:
  Vector c_;
};

/// A validation problem: the model, the OCP on it (dt = 1 / N in scaled time), what the
/// transcription needs for the free final time, COPS's initial estimate and the published optimum.
struct ValidationProblem {
  std::unique_ptr<ContinuousDynamics> model;
  std::unique_ptr<OptimalControlProblem> ocp;  ///< borrows *model
  Vector x0;                                   ///< fixed initial state
  Matrix X_guess;                              ///< nx x (N + 1), COPS's initial estimate
  Matrix U_guess;                              ///< nu x N
  double T_guess = 1.0;                        ///< initial final time
  double min_final_time = 0.0;
  double max_final_time = 0.0;
  double final_time_weight = 0.0;  ///< objective weight of T (1 for minimum time)
  std::string quantity;            ///< what is compared: "h_f" or "t_f"
  double published_value = 0.0;
  int published_intervals = 0;  ///< COPS's nh for published_value
  bool value_is_final_time = false;
  /// The compared quantity from a solution's objective and final time.
  double reportedValue(double objective, double final_time) const {
    return value_is_final_time ? final_time : -objective;
  }
};

/// COPS problem 10: maximise the final height; published h_f = 1.01283 at nh = 400.
/// Throws octane::Error for intervals < 1.
ValidationProblem goddardRocketProblem(int intervals);
/// COPS problem 8: minimum time; published t_f = 9.14138 at nh = 200.
/// Throws octane::Error for intervals < 1.
ValidationProblem robotArmProblem(int intervals);

}  // namespace octane::models
