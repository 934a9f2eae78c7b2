#include "octane/experiments/harness/simulated_plant.hpp"

namespace octane::experiments {

SimulatedPlant::SimulatedPlant(const ContinuousDynamics& model,
                               const solvers::CvodeSettings& settings)
    : Plant(model.name(), model.nx(), model.nu(), model.stateNames(), model.inputNames()),
      simulator_(std::make_unique<PlantSimulator>(model, settings)),
      u_applied_(Vector::Zero(model.nu())) {}

void SimulatedPlant::setInputSaturation(std::function<void(VectorRef u)> saturate) {
  saturate_ = std::move(saturate);
}

// The simulator restarts CVODE at every step (the held input jumps between samples), so there is
// no integrator state to clear between runs.
void SimulatedPlant::doReset(double, const VectorCRef&) {}

void SimulatedPlant::doStep(double t, double dt, VectorRef x, const VectorCRef& u) {
  if (!saturate_) {
    simulator_->step(t, dt, x, u);
    return;
  }
  doAppliedInput(t, u, u_applied_);
  simulator_->step(t, dt, x, u_applied_);
}

void SimulatedPlant::doAppliedInput(double, const VectorCRef& u, VectorRef applied) const {
  applied = u;
  if (saturate_) saturate_(applied);
}

}  // namespace octane::experiments
