#pragma once
/// @file
/// The optimal control problem description that transcriptions (LQR, allocation, qLPV-NMPC,
/// multiple shooting) turn into solver input:
///
///   min  sum_{k<N} l(x_k, u_k; r_k) + l_N(x_N; r_N)                 (discrete: per node)
///        + int_0^T sum_i w_i L_i(x(t), u(t)) dt + sum_j w_j phi_j(x(T), T)   (continuous time)
///   s.t. x' = f(x, u, p) on N intervals of length dt (or T / N, T free), stage and terminal
///        constraints, lower <= int_0^T h(x(t), u(t)) dt <= upper.
///
/// Two kinds of objective live side by side. The stage and terminal costs are the discrete
/// objective of the sampled-data controllers (LQR, qLPV-NMPC, MPC by multiple shooting): a plain
/// sum over the nodes, with no interval length in it. The Lagrange terms (addLagrangeTerm) are
/// integrals over time, which the transcription integrates (multiple shooting: along the
/// integrator's stages, so with the integrator's order, and scaled by the interval length, T / N
/// when T is free); the Mayer terms (addMayerTerm) are functions of the final state and the final
/// time. A final time is either fixed (N dt) or free (FreeFinalTime: a decision variable with
/// finite bounds). Model parameters may be decision variables too (addFreeParameter).
/// docs/problems.md walks through a problem written this way.
///
/// The references r_k are not part of the description: a transcription takes them per solve
/// (e.g. MultipleShootingNlp::setReferences), so one problem may serve several controllers.
///
/// The problem borrows its dynamics model (which must outlive it) and owns its terms. Every
/// add*() checks the term's dimensions against the model and throws octane::Error naming the
/// term; validate() checks the whole description again.

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/dynamics.hpp"

namespace octane {

/// A free final time: T is a decision variable in [lower, upper], 0 < lower <= upper < inf,
/// started from guess (NaN: the midpoint of the bounds).
struct FreeFinalTime {
  double lower = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();
  double guess = std::numeric_limits<double>::quiet_NaN();
  /// Throws octane::Error naming "free final time T" and the missing or invalid bound.
  void validate() const;
  /// guess, or the midpoint of the bounds when guess is NaN.
  double initialGuess() const;
};

/// A model parameter made a decision variable of the problem: p[index] in [lower, upper]
/// (infinite bounds allowed), one value over the whole horizon, started from guess.
struct FreeParameter {
  int index = 0;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  double guess = 0.0;
};

class OptimalControlProblem {
 public:
  /// Fixed final time T = horizon * dt. Throws octane::Error for horizon < 1 or a non-positive
  /// or non-finite dt.
  OptimalControlProblem(const ContinuousDynamics& dynamics, int horizon, double dt);
  /// Free final time: N intervals of length T / N, T a decision variable within final_time's
  /// bounds (octane::Error naming "free final time T" when a bound is missing or invalid).
  /// dt() is then the initial guess of T over N, for the transcriptions that need a sample time.
  OptimalControlProblem(const ContinuousDynamics& dynamics, int horizon, FreeFinalTime final_time);

  const ContinuousDynamics& dynamics() const noexcept { return *dynamics_; }
  int horizon() const noexcept { return horizon_; }
  double dt() const noexcept { return dt_; }
  int nx() const noexcept { return dynamics_->nx(); }
  int nu() const noexcept { return dynamics_->nu(); }

  void addStageCost(std::unique_ptr<CostTerm> term, double weight = 1.0);
  /// Terminal terms must not depend on the input.
  void addTerminalCost(std::unique_ptr<CostTerm> term, double weight = 1.0);
  void addStageConstraint(std::unique_ptr<ConstraintTerm> term);
  /// Terminal constraints must not depend on the input.
  void addTerminalConstraint(std::unique_ptr<ConstraintTerm> term);

  /// Adds w * int_0^T L(x(t), u(t)) dt to the objective. L is evaluated with zero references
  /// (x_ref = 0, u_ref = 0); its units are the objective's per unit of time.
  void addLagrangeTerm(std::unique_ptr<CostTerm> term, double weight = 1.0);
  /// Adds w * phi(x(T), T): term is a cost over (x_N, T), nx + 1 entries with T last, and no
  /// input (nu = 0, e.g. makeAutoDiffCost<NX + 1, 0>). With a fixed final time T = N dt.
  void addMayerTerm(std::unique_ptr<CostTerm> term, double weight = 1.0);
  /// lower <= int_0^T h(x(t), u(t)) dt <= upper, the bounds being the term's own (an isoperimetric
  /// constraint: a fixed length, an energy budget). Integrated like the Lagrange terms.
  void addIntegralConstraint(std::unique_ptr<ConstraintTerm> term);
  /// lower <= x[state] <= upper along the path, the state given by its name (stateNames()):
  /// octane::Error naming the state and listing the model's states when there is none of that
  /// name. Enforced where the transcription enforces state bounds (multiple shooting: at every
  /// node after the initial one, x_1..x_N; not between the nodes).
  void addStateBound(const std::string& state, double lower, double upper);
  /// The same for an input by name (inputNames()), enforced on every held input u_0..u_{N-1}.
  void addInputBound(const std::string& input, double lower, double upper);

  void setParameters(const VectorCRef& p);
  /// Makes the model parameter p[index] a decision variable in [lower, upper] (a static
  /// parameter: one value over the horizon), started from guess (NaN: the problem's parameter
  /// value, projected onto the bounds). octane::Error naming the index when the model has no
  /// such parameter, it is free already, or the bounds are empty or NaN.
  void addFreeParameter(int index, double lower, double upper,
                        double guess = std::numeric_limits<double>::quiet_NaN());
  const std::vector<FreeParameter>& freeParameters() const noexcept { return free_parameters_; }

  bool hasFreeFinalTime() const noexcept { return free_final_time_.has_value(); }
  /// The free final time's bounds; octane::Error when the final time is fixed.
  const FreeFinalTime& freeFinalTime() const;
  const CostSum& lagrangeCost() const noexcept { return lagrange_cost_; }
  const CostSum& mayerCost() const noexcept { return mayer_cost_; }
  const std::vector<std::unique_ptr<ConstraintTerm>>& integralConstraints() const noexcept {
    return integral_constraints_;
  }

  const CostSum& stageCost() const noexcept { return stage_cost_; }
  const CostSum& terminalCost() const noexcept { return terminal_cost_; }
  const std::vector<std::unique_ptr<ConstraintTerm>>& stageConstraints() const noexcept {
    return stage_constraints_;
  }
  const std::vector<std::unique_ptr<ConstraintTerm>>& terminalConstraints() const noexcept {
    return terminal_constraints_;
  }
  const Vector& parameters() const noexcept { return parameters_; }

  /// Re-checks every dimension and value; throws octane::Error naming the first offender.
  void validate() const;

 private:
  const ContinuousDynamics* dynamics_;
  int horizon_;
  double dt_;
  CostSum stage_cost_;
  CostSum terminal_cost_;
  std::vector<std::unique_ptr<ConstraintTerm>> stage_constraints_;
  std::vector<std::unique_ptr<ConstraintTerm>> terminal_constraints_;
  Vector parameters_;
  std::optional<FreeFinalTime> free_final_time_;
  CostSum lagrange_cost_;
  CostSum mayer_cost_;
  std::vector<std::unique_ptr<ConstraintTerm>> integral_constraints_;
  std::vector<FreeParameter> free_parameters_;
};

}  // namespace octane
