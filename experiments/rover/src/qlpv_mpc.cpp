#include "octane/experiments/rover/qlpv_mpc.hpp"

#include <sstream>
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
  a.weights = s.effort;
  a.joint_torque_limit = s.joint_torque_limit;
  a.wheel_torque_limit = s.wheel_torque_limit;
  return a;
}

RoverQlpvMpcSettings resolved(RoverQlpvMpcSettings s, const RoverSystem& model) {
  s.validate();
  resolveRoverLimits(model.parameters(), s.joint_torque_limit, s.wheel_torque_limit);
  return s;
}

}  // namespace

void RoverQlpvMpcSettings::validate() const {
  problem().validate("RoverQlpvMpcSettings");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    std::ostringstream os;
    os << "RoverQlpvMpcSettings.tolerance: expected a finite change > 0, got " << tolerance;
    throw Error(os.str());
  }
  if (max_iterations < 1) {
    throw Error("RoverQlpvMpcSettings.max_iterations: expected an integer >= 1, got " +
                std::to_string(max_iterations));
  }
  if (threads < 1) {
    throw Error("RoverQlpvMpcSettings.threads: expected an integer >= 1, got " +
                std::to_string(threads));
  }
  nested("qp", [&] { qp.validate(); });
  nested("qlpv", [&] { qlpv.validate(); });
  nested("fallback_stage1", [&] { fallback_stage1.validate(); });
}

RoverProblemSettings RoverQlpvMpcSettings::problem() const {
  RoverProblemSettings p;
  p.horizon = horizon;
  p.dt = dt;
  p.tracking = tracking;
  p.effort = effort;
  p.terminal_scale = terminal_scale;
  p.joint_torque_limit = joint_torque_limit;
  p.wheel_torque_limit = wheel_torque_limit;
  return p;
}

formulations::QlpvMpcSettings RoverQlpvMpcSettings::mpc() const {
  formulations::QlpvMpcSettings m;
  m.mode = mode;
  m.tolerance = tolerance;
  m.max_iterations = max_iterations;
  m.scheduling_point = scheduling_point;
  m.threads = threads;
  m.qp = qp;
  m.qp_solver = qp_solver;
  // The exact realisation's rollout is a trajectory of the model: the first QP is built along
  // it (docs/qlpv_mpc.md, "The scheduling iteration").
  m.cold_start = formulations::ColdStart::Rollout;
  return m;
}

RoverQlpvMpcController::RoverQlpvMpcController(std::string name, const RoverSystem& model,
                                               const RoverReference& reference,
                                               RoverQlpvMpcSettings settings)
    : Controller(std::move(name), RoverSystem::kNx, RoverSystem::kNu),
      settings_(resolved(std::move(settings), model)),
      problem_(makeRoverProblem(model, settings_.problem())),
      qlpv_(model, settings_.qlpv),
      torque_map_(model.arm(0).drive().torqueMap()) {
  auto fallback = std::make_unique<RoverAllocationController>(
      this->name() + " fallback", model, reference.load(), fallbackSettings(settings_));
  fallback_ = fallback.get();
  mpc_ = std::make_unique<formulations::QlpvMpcController>(this->name(), *problem_, qlpv_,
                                                           settings_.mpc(), std::move(fallback));
}

RoverQlpvMpcController::~RoverQlpvMpcController() = default;

void RoverQlpvMpcController::doReset(double t0, const VectorCRef& x0) { mpc_->reset(t0, x0); }

void RoverQlpvMpcController::doComputeInput(double t, const VectorCRef& x,
                                            const ReferenceTrajectory& reference, VectorRef u,
                                            ControllerStats& stats) {
  mpc_->computeInput(t, x, reference, u, stats);
}

}  // namespace octane::experiments
