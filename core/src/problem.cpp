#include "octane/core/problem.hpp"

#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

OptimalControlProblem::OptimalControlProblem(const ContinuousDynamics& dynamics, int horizon,
                                             double dt)
    : dynamics_(&dynamics),
      horizon_(horizon),
      dt_(dt),
      stage_cost_("stage cost", dynamics.nx(), dynamics.nu()),
      terminal_cost_("terminal cost", dynamics.nx(), dynamics.nu()),
      parameters_(dynamics.defaultParameters()) {
  if (horizon < 1) {
    throw Error("optimal control problem: horizon N must be >= 1, got " + std::to_string(horizon));
  }
  requirePositive("optimal control problem: sample time dt", dt);
}

void OptimalControlProblem::addStageCost(std::unique_ptr<CostTerm> term, double weight) {
  stage_cost_.add(std::move(term), weight);
}

void OptimalControlProblem::addTerminalCost(std::unique_ptr<CostTerm> term, double weight) {
  if (term && term->dependsOnInput()) {
    throw Error("terminal cost '" + term->name() + "' depends on the input u");
  }
  terminal_cost_.add(std::move(term), weight);
}

namespace {
void checkConstraint(const std::string& where, const ConstraintTerm* term, int nx, int nu) {
  if (!term) throw Error(where + ": cannot add an empty constraint");
  if (term->nx() != nx || term->nu() != nu) {
    throw Error(where + " '" + term->name() + "' has nx=" + std::to_string(term->nx()) +
                ", nu=" + std::to_string(term->nu()) + " but the model has nx=" +
                std::to_string(nx) + ", nu=" + std::to_string(nu));
  }
}
}  // namespace

void OptimalControlProblem::addStageConstraint(std::unique_ptr<ConstraintTerm> term) {
  checkConstraint("stage constraint", term.get(), nx(), nu());
  stage_constraints_.push_back(std::move(term));
}

void OptimalControlProblem::addTerminalConstraint(std::unique_ptr<ConstraintTerm> term) {
  checkConstraint("terminal constraint", term.get(), nx(), nu());
  if (term->dependsOnInput()) {
    throw Error("terminal constraint '" + term->name() + "' depends on the input u");
  }
  terminal_constraints_.push_back(std::move(term));
}

void OptimalControlProblem::setParameters(const VectorCRef& p) {
  requireSize("optimal control problem: parameters p", p.size(), dynamics_->np());
  requireFinite("optimal control problem: parameters p", p);
  parameters_ = p;
}

void OptimalControlProblem::validate() const {
  for (std::size_t i = 0; i < stage_cost_.size(); ++i) {
    const auto& t = stage_cost_.term(i);
    if (t.nx() != nx() || t.nu() != nu()) throw Error("stage cost '" + t.name() + "': dimension mismatch");
  }
  for (std::size_t i = 0; i < terminal_cost_.size(); ++i) {
    const auto& t = terminal_cost_.term(i);
    if (t.dependsOnInput()) throw Error("terminal cost '" + t.name() + "' depends on the input u");
  }
  for (const auto& c : stage_constraints_) checkConstraint("stage constraint", c.get(), nx(), nu());
  for (const auto& c : terminal_constraints_) {
    checkConstraint("terminal constraint", c.get(), nx(), nu());
    if (c->dependsOnInput()) throw Error("terminal constraint '" + c->name() + "' depends on the input u");
  }
  if (stage_cost_.size() == 0 && terminal_cost_.size() == 0) {
    throw Error("optimal control problem: no cost terms were added");
  }
  requireSize("optimal control problem: parameters p", parameters_.size(), dynamics_->np());
}

}  // namespace octane
