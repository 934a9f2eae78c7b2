#include "octane/experiments/harness/runner.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane::experiments {

const char* toString(RunEnd end) noexcept {
  switch (end) {
    case RunEnd::Completed:
      return "completed";
    case RunEnd::PlantFailed:
      return "plant_failed";
    case RunEnd::ControllerFailed:
      return "controller_failed";
  }
  return "unknown";
}

void RunSettings::validate() const {
  requirePositive("run settings duration", duration);
  requirePositive("run settings dt", dt);
  if (dt > duration) {
    throw Error("run settings dt: expected dt <= duration (" + formatNumber(duration) +
                " s), got " + formatNumber(dt));
  }
  const double n = std::round(duration / dt);
  if (std::abs(n * dt - duration) > 1e-9 * duration) {
    throw Error("run settings duration: expected a whole multiple of dt = " + formatNumber(dt) +
                " s, got " + formatNumber(duration) + " s");
  }
  if (n > 1e8) throw Error("run settings: duration / dt is too large (" + formatNumber(n) + ")");
  requireFinite("run settings x0", x0);
}

int RunSettings::steps() const { return static_cast<int>(std::lround(duration / dt)); }

ClosedLoopRunner::ClosedLoopRunner(Plant& plant, Controller& controller,
                                   const ReferenceTrajectory& reference, RunSettings settings)
    : plant_(&plant),
      controller_(&controller),
      reference_(&reference),
      settings_(std::move(settings)) {
  settings_.validate();
  const int nx = plant.nx();
  const int nu = plant.nu();
  requireSize("run settings x0 (plant '" + plant.name() + "' state)", settings_.x0.size(), nx);
  if (controller.nx() != nx || controller.nu() != nu) {
    throw Error("closed loop: controller '" + controller.name() +
                "' has nx=" + std::to_string(controller.nx()) +
                ", nu=" + std::to_string(controller.nu()) + " but plant '" + plant.name() +
                "' has nx=" + std::to_string(nx) + ", nu=" + std::to_string(nu));
  }
  if (reference.nx() != nx || reference.nu() != nu) {
    throw Error("closed loop: reference has nx=" + std::to_string(reference.nx()) +
                ", nu=" + std::to_string(reference.nu()) + " but plant '" + plant.name() +
                "' has nx=" + std::to_string(nx) + ", nu=" + std::to_string(nu));
  }
  record_.controller = controller.name();
  record_.state_names = plant.stateNames();
  record_.input_names = plant.inputNames();
  record_.dt = settings_.dt;
  size();
  u_ref_final_ = Vector::Zero(nu);
}

void ClosedLoopRunner::size() {
  const int n = settings_.steps();
  const int nx = plant_->nx();
  const int nu = plant_->nu();
  record_.t.resize(n + 1);
  // t_k = k dt exactly (not accumulated), so sample times do not drift over long runs.
  for (int k = 0; k <= n; ++k) record_.t[k] = static_cast<double>(k) * settings_.dt;
  record_.x = Matrix::Zero(nx, n + 1);
  record_.x_measured = Matrix::Zero(nx, n + 1);
  record_.x_ref = Matrix::Zero(nx, n + 1);
  record_.u = Matrix::Zero(nu, n);
  record_.u_applied = Matrix::Zero(nu, n);
  record_.u_ref = Matrix::Zero(nu, n);
  record_.stats.assign(static_cast<std::size_t>(n), ControllerStats{});
  record_.compute_time = Vector::Zero(n);
  record_.end = RunEnd::Completed;
  record_.end_message.clear();
}

// Off the success path: allocation is fine here. Samples 0..k stay (x_k was the last good state),
// steps 0..k-1 stay (step k's input did not reach a valid next state, or was never computed).
void ClosedLoopRunner::endEarly(int k, RunEnd end, const std::exception& failure) {
  RunRecord& r = record_;
  std::ostringstream os;
  os << "closed loop of controller '" << r.controller << "': ";
  if (end == RunEnd::PlantFailed) {
    os << "the plant failed in the step from t=" << r.t[k] << " s";
  } else {
    os << "the controller failed at t=" << r.t[k] << " s";
  }
  os << " (step " << k + 1 << " of " << r.steps() << "): " << failure.what();
  r.end = end;
  r.end_message = os.str();
  const auto samples = static_cast<Eigen::Index>(k + 1);
  r.t.conservativeResize(samples);
  r.x.conservativeResize(Eigen::NoChange, samples);
  r.x_measured.conservativeResize(Eigen::NoChange, samples);
  r.x_ref.conservativeResize(Eigen::NoChange, samples);
  r.u.conservativeResize(Eigen::NoChange, k);
  r.u_applied.conservativeResize(Eigen::NoChange, k);
  r.u_ref.conservativeResize(Eigen::NoChange, k);
  r.stats.resize(static_cast<std::size_t>(k));
  r.compute_time.conservativeResize(k);
}

const RunRecord& ClosedLoopRunner::run(RunObserver* observer) {
  using Clock = std::chrono::steady_clock;
  RunRecord& r = record_;
  if (r.end != RunEnd::Completed) size();  // the previous run was cut short
  const int n = r.steps();
  const double dt = settings_.dt;
  r.x.setZero();
  r.x_measured.setZero();
  r.x_ref.setZero();
  r.u.setZero();
  r.u_applied.setZero();
  r.u_ref.setZero();
  r.compute_time.setZero();
  for (auto& s : r.stats) s = ControllerStats{};

  r.x.col(0) = settings_.x0;
  plant_->reset(0.0, settings_.x0);
  controller_->reset(0.0, settings_.x0);
  if (observer != nullptr) observer->onStart(r.controller, n);
  for (int k = 0; k < n; ++k) {
    const double t = r.t[k];
    reference_->evaluate(t, r.x_ref.col(k), r.u_ref.col(k));
    plant_->measure(t, r.x.col(k), r.x_measured.col(k));
    const auto start = Clock::now();
    try {
      controller_->computeInput(t, r.x_measured.col(k), *reference_, r.u.col(k),
                                r.stats[static_cast<std::size_t>(k)]);
    } catch (const std::exception& failure) {
      endEarly(k, RunEnd::ControllerFailed, failure);
      if (observer != nullptr) observer->onFinish(r);
      return r;
    }
    const auto stop = Clock::now();
    r.compute_time[k] = std::chrono::duration<double>(stop - start).count();
    r.x.col(k + 1) = r.x.col(k);
    plant_->appliedInput(t, r.u.col(k), r.u_applied.col(k));
    plant_->noteComputeTime(r.compute_time[k]);
    try {
      plant_->step(t, dt, r.x.col(k + 1), r.u.col(k));
    } catch (const Error& failure) {
      endEarly(k, RunEnd::PlantFailed, failure);
      if (observer != nullptr) observer->onFinish(r);
      return r;
    }
    if (observer != nullptr) observer->onStep(k + 1, n);
  }
  plant_->measure(r.t[n], r.x.col(n), r.x_measured.col(n));
  reference_->evaluate(r.t[n], r.x_ref.col(n), u_ref_final_);
  if (observer != nullptr) observer->onFinish(r);
  return r;
}

RunRecord runClosedLoop(Plant& plant, Controller& controller, const ReferenceTrajectory& reference,
                        const RunSettings& settings, RunObserver* observer) {
  ClosedLoopRunner runner(plant, controller, reference, settings);
  runner.run(observer);
  return runner.record();
}

}  // namespace octane::experiments
