#include "octane/experiments/harness/plant.hpp"

#include <sstream>
#include <utility>

#include "octane/core/error.hpp"

namespace octane::experiments {

namespace {

std::vector<std::string> namesOrDefault(std::vector<std::string> names, int n, const char* prefix,
                                        const std::string& what) {
  if (names.empty()) {
    names.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      names.push_back(std::string(prefix) + "[" + std::to_string(i) + "]");
  }
  requireSize(what, static_cast<Eigen::Index>(names.size()), n);
  return names;
}

}  // namespace

Plant::Plant(std::string name, int nx, int nu, std::vector<std::string> state_names,
             std::vector<std::string> input_names)
    : name_(std::move(name)), nx_(nx), nu_(nu) {
  if (nx < 1 || nu < 1) throw Error("plant '" + name_ + "': expected nx >= 1 and nu >= 1");
  state_names_ =
      namesOrDefault(std::move(state_names), nx, "x", "plant '" + name_ + "' state names");
  input_names_ =
      namesOrDefault(std::move(input_names), nu, "u", "plant '" + name_ + "' input names");
}

void Plant::reset(double t0, const VectorCRef& x0) {
  if (x0.size() != nx_) requireSize("plant '" + name_ + "' initial state", x0.size(), nx_);
  if (!x0.allFinite()) requireFinite("plant '" + name_ + "' initial state", x0);
  doReset(t0, x0);
}

void Plant::step(double t, double dt, VectorRef x, const VectorCRef& u) {
  // Messages are built only on the error path: step() runs inside the control loop.
  if (x.size() != nx_) requireSize("plant '" + name_ + "' state x", x.size(), nx_);
  if (u.size() != nu_) requireSize("plant '" + name_ + "' input u", u.size(), nu_);
  if (!(dt > 0.0)) requirePositive("plant '" + name_ + "' step dt", dt);
  doStep(t, dt, x, u);
  if (!x.allFinite()) {
    std::ostringstream os;  // %g-style numbers
    os << "plant '" << name_ << "' state after the step from t=" << t;
    requireFinite(os.str(), x);
  }
}

void Plant::appliedInput(double t, const VectorCRef& u, VectorRef applied) const {
  if (u.size() != nu_) requireSize("plant '" + name_ + "' input u", u.size(), nu_);
  if (applied.size() != nu_)
    requireSize("plant '" + name_ + "' applied input", applied.size(), nu_);
  doAppliedInput(t, u, applied);
}

void Plant::measure(double t, const VectorCRef& x, VectorRef measured) {
  if (x.size() != nx_) requireSize("plant '" + name_ + "' state x", x.size(), nx_);
  if (measured.size() != nx_) {
    requireSize("plant '" + name_ + "' measured state", measured.size(), nx_);
  }
  doMeasure(t, x, measured);
}

void Plant::doAppliedInput(double, const VectorCRef& u, VectorRef applied) const { applied = u; }

void Plant::doMeasure(double, const VectorCRef& x, VectorRef measured) { measured = x; }

}  // namespace octane::experiments
