#pragma once
/// @file
/// The one plant simulator of octane: integrates a continuous-time model over each sample with
/// the input held, by SUNDIALS CVODE (solvers/sundials). Every controller in a comparison drives
/// the same simulator, so differences in results come from the controllers alone.

#include <memory>

#include "octane/core/dynamics.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace octane::experiments {

class PlantSimulator {
 public:
  /// Borrows the model (it must outlive the simulator). Throws octane::Error on bad settings.
  explicit PlantSimulator(const ContinuousDynamics& model,
                          const solvers::CvodeSettings& settings = {});
  ~PlantSimulator();
  PlantSimulator(const PlantSimulator&) = delete;
  PlantSimulator& operator=(const PlantSimulator&) = delete;

  const ContinuousDynamics& model() const noexcept { return *model_; }

  /// Advances x from t to t + dt with u held (x is overwritten). Throws octane::Error naming the
  /// time and CVODE's status if the integration fails, or if x/u have wrong sizes or NaNs.
  /// Does not allocate.
  void step(double t, double dt, VectorRef x, const VectorCRef& u);
  /// The same with explicit model parameters p.
  void step(double t, double dt, VectorRef x, const VectorCRef& u, const VectorCRef& p);

  /// Integrator counters accumulated since construction (steps, rhs and Jacobian evaluations).
  const solvers::IntegratorStats& stats() const noexcept;

 private:
  class Ode;
  const ContinuousDynamics* model_;
  std::unique_ptr<Ode> ode_;
  std::unique_ptr<solvers::CvodeIntegrator> integrator_;
  Vector p_;
};

}  // namespace octane::experiments
