#include "octane/core/controller.hpp"

#include <algorithm>
#include <utility>

#include "octane/core/error.hpp"

namespace octane {

std::string_view toString(SolveStatus status) noexcept {
  switch (status) {
    case SolveStatus::Success: return "success";
    case SolveStatus::MaxIterations: return "max_iterations";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::NumericalError: return "numerical_error";
    case SolveStatus::InvalidInput: return "invalid_input";
    case SolveStatus::Fallback: return "fallback";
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

Controller::Controller(std::string name, int nx, int nu) : name_(std::move(name)), nx_(nx), nu_(nu) {
  if (nx < 1 || nu < 1) throw Error("controller '" + name_ + "': expected nx >= 1 and nu >= 1");
}

void Controller::reset(double t0, const VectorCRef& x0) {
  // Messages are built only on failure, so a reset between runs does not allocate.
  if (x0.size() != nx_) requireSize("controller '" + name_ + "' initial state", x0.size(), nx_);
  if (!x0.allFinite()) requireFinite("controller '" + name_ + "' initial state", x0);
  doReset(t0, x0);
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
  if (!x.allFinite()) requireFinite("controller '" + name_ + "' state x at t=" + std::to_string(t), x);
  stats = ControllerStats{};
  doComputeInput(t, x, reference, u, stats);
  if (!u.allFinite()) {
    requireFinite("controller '" + name_ + "' produced input u at t=" + std::to_string(t), u);
  }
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
