#include "octane/core/problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void FreeFinalTime::validate() const {
  auto bad = [](const char* which, double v) {
    return Error(std::string("free final time T: the ") + which +
                 " bound is required and must be finite and > 0, got " + number(v) +
                 " (set FreeFinalTime{.lower, .upper})");
  };
  if (!std::isfinite(lower) || !(lower > 0.0)) throw bad("lower", lower);
  if (!std::isfinite(upper) || !(upper > 0.0)) throw bad("upper", upper);
  if (lower > upper) {
    throw Error("free final time T: expected lower <= upper, got " + number(lower) + " > " +
                number(upper));
  }
  if (!std::isnan(guess) && !(guess >= lower && guess <= upper)) {
    throw Error("free final time T: the guess " + number(guess) + " lies outside [" +
                number(lower) + ", " + number(upper) + "]");
  }
}

double FreeFinalTime::initialGuess() const {
  return std::isnan(guess) ? 0.5 * (lower + upper) : guess;
}

OptimalControlProblem::OptimalControlProblem(const ContinuousDynamics& dynamics, int horizon,
                                             double dt)
    : dynamics_(&dynamics),
      horizon_(horizon),
      dt_(dt),
      stage_cost_("stage cost", dynamics.nx(), dynamics.nu()),
      terminal_cost_("terminal cost", dynamics.nx(), dynamics.nu()),
      parameters_(dynamics.defaultParameters()),
      lagrange_cost_("Lagrange terms", dynamics.nx(), dynamics.nu()),
      mayer_cost_("Mayer terms", dynamics.nx() + 1, 0) {
  if (horizon < 1) {
    throw Error("optimal control problem: horizon N must be >= 1, got " + std::to_string(horizon));
  }
  requirePositive("optimal control problem: sample time dt", dt);
}

OptimalControlProblem::OptimalControlProblem(const ContinuousDynamics& dynamics, int horizon,
                                             FreeFinalTime final_time)
    : dynamics_(&dynamics),
      horizon_(horizon),
      dt_(1.0),
      stage_cost_("stage cost", dynamics.nx(), dynamics.nu()),
      terminal_cost_("terminal cost", dynamics.nx(), dynamics.nu()),
      parameters_(dynamics.defaultParameters()),
      lagrange_cost_("Lagrange terms", dynamics.nx(), dynamics.nu()),
      mayer_cost_("Mayer terms", dynamics.nx() + 1, 0) {
  if (horizon < 1) {
    throw Error("optimal control problem: horizon N must be >= 1, got " + std::to_string(horizon));
  }
  final_time.validate();
  free_final_time_ = final_time;
  dt_ = final_time.initialGuess() / horizon;
}

const FreeFinalTime& OptimalControlProblem::freeFinalTime() const {
  if (!free_final_time_) throw Error("optimal control problem: the final time is fixed (N dt)");
  return *free_final_time_;
}

void OptimalControlProblem::addLagrangeTerm(std::unique_ptr<CostTerm> term, double weight) {
  lagrange_cost_.add(std::move(term), weight);
}

void OptimalControlProblem::addMayerTerm(std::unique_ptr<CostTerm> term, double weight) {
  if (term && (term->nx() != nx() + 1 || term->nu() != 0)) {
    throw Error("Mayer term '" + term->name() + "' has nx=" + std::to_string(term->nx()) +
                ", nu=" + std::to_string(term->nu()) +
                "; a Mayer term is a function of (x_N, T): "
                "expected nx=" +
                std::to_string(nx() + 1) + " (the model's " + std::to_string(nx()) +
                " states, then T) and nu=0");
  }
  mayer_cost_.add(std::move(term), weight);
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
                ", nu=" + std::to_string(term->nu()) +
                " but the model has nx=" + std::to_string(nx) + ", nu=" + std::to_string(nu));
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

void OptimalControlProblem::addIntegralConstraint(std::unique_ptr<ConstraintTerm> term) {
  checkConstraint("integral constraint", term.get(), nx(), nu());
  integral_constraints_.push_back(std::move(term));
}

namespace {

int findName(const std::vector<std::string>& names, const std::string& name, const char* kind,
             const std::string& model) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
  throw Error(std::string("optimal control problem: path bound on ") + kind + " '" + name +
              "': model '" + model + "' has no " + kind + " of that name (its " + kind +
              "s: " + list + ")");
}

void checkBoundPair(const std::string& what, double lower, double upper) {
  if (std::isnan(lower) || std::isnan(upper) || lower > upper) {
    throw Error("optimal control problem: path bound on " + what +
                ": expected lower <= upper, got [" + number(lower) + ", " + number(upper) + "]");
  }
}

}  // namespace

void OptimalControlProblem::addStateBound(const std::string& state, double lower, double upper) {
  const int i = findName(dynamics_->stateNames(), state, "state", dynamics_->name());
  checkBoundPair("state '" + state + "'", lower, upper);
  const double inf = std::numeric_limits<double>::infinity();
  Vector lo = Vector::Constant(nx(), -inf);
  Vector hi = Vector::Constant(nx(), inf);
  lo[i] = lower;
  hi[i] = upper;
  auto term = std::make_unique<StateBounds>("path bound on " + state, lo, hi, nu());
  std::vector<std::string> rows(static_cast<std::size_t>(nx()));
  for (int j = 0; j < nx(); ++j)
    rows[static_cast<std::size_t>(j)] =
        "path bound on " + dynamics_->stateNames()[static_cast<std::size_t>(j)];
  term->setRowNames(std::move(rows));
  addStageConstraint(std::move(term));
}

void OptimalControlProblem::addInputBound(const std::string& input, double lower, double upper) {
  const int i = findName(dynamics_->inputNames(), input, "input", dynamics_->name());
  checkBoundPair("input '" + input + "'", lower, upper);
  const double inf = std::numeric_limits<double>::infinity();
  Vector lo = Vector::Constant(nu(), -inf);
  Vector hi = Vector::Constant(nu(), inf);
  lo[i] = lower;
  hi[i] = upper;
  addStageConstraint(std::make_unique<InputBounds>("path bound on " + input, nx(), lo, hi));
}

void OptimalControlProblem::setParameters(const VectorCRef& p) {
  requireSize("optimal control problem: parameters p", p.size(), dynamics_->np());
  requireFinite("optimal control problem: parameters p", p);
  parameters_ = p;
}

void OptimalControlProblem::addFreeParameter(int index, double lower, double upper, double guess) {
  const std::string what =
      "optimal control problem: free parameter p[" + std::to_string(index) + "]";
  if (index < 0 || index >= dynamics_->np()) {
    throw Error(what + ": model '" + dynamics_->name() + "' has " +
                std::to_string(dynamics_->np()) + " parameters (indices 0.." +
                std::to_string(dynamics_->np() - 1) + ")");
  }
  for (const FreeParameter& f : free_parameters_) {
    if (f.index == index) throw Error(what + " is free already");
  }
  if (std::isnan(lower) || std::isnan(upper) || lower > upper) {
    throw Error(what + ": expected bounds lower <= upper, got [" + number(lower) + ", " +
                number(upper) + "]");
  }
  if (std::isnan(guess)) guess = std::min(std::max(parameters_[index], lower), upper);
  if (!(guess >= lower && guess <= upper) || !std::isfinite(guess)) {
    throw Error(what + ": the guess " + number(guess) + " lies outside [" + number(lower) + ", " +
                number(upper) + "]");
  }
  free_parameters_.push_back({index, lower, upper, guess});
}

void OptimalControlProblem::validate() const {
  for (std::size_t i = 0; i < stage_cost_.size(); ++i) {
    const auto& t = stage_cost_.term(i);
    if (t.nx() != nx() || t.nu() != nu())
      throw Error("stage cost '" + t.name() + "': dimension mismatch");
  }
  for (std::size_t i = 0; i < terminal_cost_.size(); ++i) {
    const auto& t = terminal_cost_.term(i);
    if (t.dependsOnInput()) throw Error("terminal cost '" + t.name() + "' depends on the input u");
  }
  for (const auto& c : stage_constraints_) checkConstraint("stage constraint", c.get(), nx(), nu());
  for (const auto& c : terminal_constraints_) {
    checkConstraint("terminal constraint", c.get(), nx(), nu());
    if (c->dependsOnInput())
      throw Error("terminal constraint '" + c->name() + "' depends on the input u");
  }
  for (const auto& c : integral_constraints_)
    checkConstraint("integral constraint", c.get(), nx(), nu());
  if (free_final_time_) free_final_time_->validate();
  // A minimum-time problem has no cost term but its Mayer term T; a free final time alone
  // (a feasibility problem in T) needs none either.
  if (stage_cost_.size() == 0 && terminal_cost_.size() == 0 && lagrange_cost_.size() == 0 &&
      mayer_cost_.size() == 0 && !free_final_time_) {
    throw Error("optimal control problem: no cost terms were added");
  }
  requireSize("optimal control problem: parameters p", parameters_.size(), dynamics_->np());
}

}  // namespace octane
