#pragma once
/// @file
/// The optimal control problem description that transcriptions (LQR, allocation, qLPV-NMPC,
/// multiple shooting) turn into solver input:
///
///   min  sum_{k<N} l(x_k, u_k; r_k) + l_N(x_N; r_N)
///   s.t. x' = f(x, u, p) sampled every dt, stage and terminal constraints.
///
/// The references r_k are not part of the description: a transcription takes them per solve
/// (e.g. MultipleShootingNlp::setReferences), so one problem may serve several controllers.
///
/// The problem borrows its dynamics model (which must outlive it) and owns its terms. Every
/// add*() checks the term's dimensions against the model and throws octane::Error naming the
/// term; validate() checks the whole description again.

#include <memory>
#include <vector>

#include "octane/core/constraint.hpp"
#include "octane/core/cost.hpp"
#include "octane/core/dynamics.hpp"

namespace octane {

class OptimalControlProblem {
 public:
  /// Throws octane::Error for horizon < 1 or a non-positive or non-finite dt.
  OptimalControlProblem(const ContinuousDynamics& dynamics, int horizon, double dt);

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

  void setParameters(const VectorCRef& p);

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
};

}  // namespace octane
