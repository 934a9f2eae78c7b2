#pragma once
/// @file
/// The one plant simulator of octane: integrates a continuous-time model over each sample with
/// the input held, by SUNDIALS CVODE (solvers/sundials). Every controller in a comparison drives
/// the same simulator, so differences in results come from the controllers alone.
///
/// The model and the held input become an OdeSystem x' = f(x, u, p_model) with the parameter
/// vector (u, p_model); CVODE's Newton iterations use the model's analytic fx.
/// @code
///   octane::experiments::PlantSimulator plant(model);   // CVODE BDF, rtol 1e-10, atol 1e-12
///   plant.step(t, 0.01, x, u);                          // x(t) -> x(t + 0.01), u held
///   plant.stepWithSensitivities(t, 0.01, x, u, A, B);   // also A = dx+/dx, B = dx+/du
/// @endcode

#include <exception>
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

  /// As step(), and also the linearisation of the sampled system (to the integration tolerance): A = dx(t+dt)/dx(t)
  /// (nx x nx) and B = dx(t+dt)/du (nx x nu), by CVODES forward sensitivities (all directions in
  /// one solve). Does not allocate after the first call.
  void stepWithSensitivities(double t, double dt, VectorRef x, const VectorCRef& u, MatrixRef A,
                             MatrixRef B);

  /// Integrator counters accumulated since construction (steps, rhs and Jacobian evaluations).
  const solvers::IntegratorStats& stats() const noexcept;

 private:
  class Ode;
  const ContinuousDynamics* model_;
  std::unique_ptr<Ode> ode_;
  std::unique_ptr<solvers::CvodeIntegrator> integrator_;
  Vector p_;    // (u, model parameters)
  Matrix S_p_;  // dx+/d(u, model parameters)

  void checkStep(double t, double dt, const VectorCRef& x, const VectorCRef& u) const;
  [[noreturn]] void rethrowWithModel(const std::exception& e) const;
};

}  // namespace octane::experiments
