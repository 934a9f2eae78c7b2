#include "octane/experiments/simulated_plant.hpp"

namespace octane::experiments {

SimulatedPlant::SimulatedPlant(const ContinuousDynamics& model,
                               const solvers::CvodeSettings& settings)
    : Plant(model.name(), model.nx(), model.nu(), model.stateNames(), model.inputNames()),
      simulator_(std::make_unique<PlantSimulator>(model, settings)) {}

// The simulator restarts CVODE at every step (the held input jumps between samples), so there is
// no integrator state to clear between runs.
void SimulatedPlant::doReset(double, const VectorCRef&) {}

void SimulatedPlant::doStep(double t, double dt, VectorRef x, const VectorCRef& u) {
  simulator_->step(t, dt, x, u);
}

}  // namespace octane::experiments
