#pragma once
/// @file
/// The production plant of the harness: a continuous-time model integrated over each sample by
/// the plant simulator (CVODE), with the input held.

#include <functional>
#include <memory>

#include "octane/core/dynamics.hpp"
#include "octane/experiments/harness/plant.hpp"
#include "octane/experiments/harness/plant_simulator.hpp"

namespace octane::experiments {

class SimulatedPlant final : public Plant {
 public:
  /// Borrows the model (it must outlive the plant). Throws octane::Error on bad settings.
  explicit SimulatedPlant(const ContinuousDynamics& model,
                          const solvers::CvodeSettings& settings = {});

  const PlantSimulator& simulator() const noexcept { return *simulator_; }
  /// Actuator saturation applied to every input before it reaches the model (a copy of u is
  /// clipped; the caller's u is unchanged). Empty (the default) passes u through.
  void setInputSaturation(std::function<void(VectorRef u)> saturate);

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doStep(double t, double dt, VectorRef x, const VectorCRef& u) override;
  void doAppliedInput(double t, const VectorCRef& u, VectorRef applied) const override;

 private:
  std::unique_ptr<PlantSimulator> simulator_;
  std::function<void(VectorRef u)> saturate_;
  Vector u_applied_;
};

}  // namespace octane::experiments
