#include "octane/experiments/rover/qlpv_mpc.hpp"

#include <utility>

#include "octane/core/error.hpp"
#include "octane/experiments/rover/limits.hpp"

namespace octane::experiments {

namespace {

template <class F>
void nested(const std::string& field, F&& check) {
  try {
    check();
  } catch (const Error& e) {
    throw Error("RoverQlpvMpcSettings." + field + ": " + e.what());
  }
}

RoverAllocationSettings fallbackSettings(const RoverQlpvMpcSettings& s) {
  RoverAllocationSettings a;
  a.allocator = RoverAllocator::OcaBox;
  a.stage1 = s.fallback_stage1;
  a.weights = s.problem.effort;
  a.joint_torque_limit = s.problem.joint_torque_limit;
  a.wheel_torque_limit = s.problem.wheel_torque_limit;
  return a;
}

RoverQlpvMpcSettings resolved(RoverQlpvMpcSettings s, const RoverSystem& model) {
  s.validate();
  resolveRoverLimits(model.parameters(), s.problem.joint_torque_limit,
                     s.problem.wheel_torque_limit);
  return s;
}

}  // namespace

formulations::QlpvMpcSettings roverQlpvMpcDefaults() {
  formulations::QlpvMpcSettings m;
  m.scheduling_point = formulations::SchedulingPoint::Midpoint;
  m.cold_start = formulations::ColdStart::Rollout;
  return m;
}

void RoverQlpvMpcSettings::validate() const {
  problem.validate("RoverQlpvMpcSettings.problem");
  nested("mpc", [&] { mpc.validate(); });
  nested("qlpv", [&] { qlpv.validate(); });
  nested("fallback_stage1", [&] { fallback_stage1.validate(); });
}

RoverQlpvMpcController::RoverQlpvMpcController(std::string name, const RoverSystem& model,
                                               const RoverReference& reference,
                                               RoverQlpvMpcSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      settings_(resolved(std::move(settings), model)),
      problem_(makeRoverProblem(model, settings_.problem)),
      qlpv_(model, settings_.qlpv),
      torque_map_(model.arm(0).drive().torqueMap()) {
  auto fallback = std::make_unique<RoverAllocationController>(
      this->name() + " fallback", model, reference.load(), fallbackSettings(settings_));
  fallback_ = fallback.get();
  mpc_ = std::make_unique<formulations::QlpvMpcController>(this->name(), *problem_, qlpv_,
                                                           settings_.mpc, std::move(fallback));
}

RoverQlpvMpcController::~RoverQlpvMpcController() = default;

void RoverQlpvMpcController::doReset(double t0, const VectorCRef& x0) { mpc_->reset(t0, x0); }

void RoverQlpvMpcController::doComputeInput(double t, const VectorCRef& x,
                                            const ReferenceTrajectory& reference, VectorRef u,
                                            ControllerStats& stats) {
  mpc_->computeInput(t, x, reference, u, stats);
}

}  // namespace octane::experiments
