#include "octane/core/controller.hpp"

#include <algorithm>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

std::string_view toString(SolveStatus status) noexcept {
  switch (status) {
    case SolveStatus::Success:
      return "success";
    case SolveStatus::MaxIterations:
      return "max_iterations";
    case SolveStatus::Infeasible:
      return "infeasible";
    case SolveStatus::NumericalError:
      return "numerical_error";
    case SolveStatus::InvalidInput:
      return "invalid_input";
    case SolveStatus::Fallback:
      return "fallback";
  }
  return "unknown";
}

std::string_view toString(NonFinite what) noexcept {
  switch (what) {
    case NonFinite::None:
      return "none";
    case NonFinite::State:
      return "state";
    case NonFinite::Reference:
      return "reference";
    case NonFinite::Output:
      return "output";
  }
  return "unknown";
}

void ControllerStats::setDetail(std::string_view text) noexcept {
  const std::size_t n = std::min(text.size(), kDetailSize - 1);
  for (std::size_t i = 0; i < n; ++i) detail[i] = text[i];
  detail[n] = '\0';
}

std::string_view ControllerStats::detailText() const noexcept {
  std::size_t n = 0;
  while (n < kDetailSize && detail[n] != '\0') ++n;
  return {detail.data(), n};
}

Controller::Controller(std::string name, int nx, int nu)
    : name_(std::move(name)), nx_(nx), nu_(nu) {
  if (nx < 1 || nu < 1) throw Error("controller '" + name_ + "': expected nx >= 1 and nu >= 1");
  last_u_ = Vector::Zero(nu);
  x_ref_ = Vector::Zero(nx);
  u_ref_ = Vector::Zero(nu);
}

void Controller::reset(double t0, const VectorCRef& x0) {
  // Messages are built only on failure, so a reset between runs does not allocate.
  if (x0.size() != nx_) requireSize("controller '" + name_ + "' initial state", x0.size(), nx_);
  if (!x0.allFinite()) requireFinite("controller '" + name_ + "' initial state", x0);
  has_last_u_ = false;
  doReset(t0, x0);
}

// The documented fallback: hold the last finite input, else the reference input, else zero.
// u_ref_ holds u_ref(t) when the reference was evaluated this step (and is checked here).
void Controller::fallbackInput(VectorRef u) const {
  if (has_last_u_) {
    u = last_u_;
  } else if (u_ref_.allFinite()) {
    u = u_ref_;
  } else {
    u.setZero();
  }
}

void Controller::computeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                              VectorRef u, ControllerStats& stats) {
  if (x.size() != nx_) requireSize("controller '" + name_ + "' state x", x.size(), nx_);
  if (u.size() != nu_) requireSize("controller '" + name_ + "' input u", u.size(), nu_);
  if (reference.nx() != nx_ || reference.nu() != nu_) {
    throw Error("controller '" + name_ + "': reference has nx=" + std::to_string(reference.nx()) +
                ", nu=" + std::to_string(reference.nu()) + " but the controller has nx=" +
                std::to_string(nx_) + ", nu=" + std::to_string(nu_));
  }
  stats = ControllerStats{};
  // Nothing non-finite passes this boundary in either direction: the controller never sees a
  // NaN state or reference, and the plant never gets a NaN input.
  reference.evaluate(t, x_ref_, u_ref_);
  if (!x.allFinite() || !x_ref_.allFinite() || !u_ref_.allFinite()) {
    stats.status = SolveStatus::Fallback;
    stats.non_finite = x.allFinite() ? NonFinite::Reference : NonFinite::State;
    fallbackInput(u);
    return;
  }
  doComputeInput(t, x, reference, u, stats);
  if (!u.allFinite()) {
    stats.status = SolveStatus::Fallback;
    stats.non_finite = NonFinite::Output;
    fallbackInput(u);
    return;
  }
  last_u_ = u;
  has_last_u_ = true;
}

namespace {
const Controller& requireInner(const std::unique_ptr<Controller>& inner) {
  if (!inner) throw Error("OwningController: expected a controller, got none");
  return *inner;
}
}  // namespace

OwningController::OwningController(Tag, std::unique_ptr<Controller> inner)
    : Controller(requireInner(inner).name(), inner->nx(), inner->nu()), inner_(std::move(inner)) {}

}  // namespace octane
