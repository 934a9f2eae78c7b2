#pragma once
/// @file
/// The one interface of every ODE integrator: x(t0) -> x(t1) of an OdeSystem, with and without
/// the forward sensitivities S_x = dx(t1)/dx(t0) and S_p = dx(t1)/dp.
///
/// Implemented by the fixed-step RK4 integrator (octane/core/rk4.hpp) and by SUNDIALS CVODES
/// (octane/solvers/sundials/cvode_integrator.hpp). Transcriptions never construct an integrator
/// of a particular kind: they take an IntegratorFactory and call it once with the OdeSystem they
/// build (the shooting intervals of multiple shooting, for instance):
/// @code
///   octane::formulations::MultipleShootingNlp nlp(problem, settings,
///                                                  octane::solvers::cvodesIntegrator(cvode));
///   octane::formulations::MultipleShootingNlp nlp2(problem, settings, octane::rk4Integrator({4}));
/// @endcode

#include <functional>
#include <memory>
#include <string_view>

#include "octane/core/ode.hpp"
#include "octane/core/types.hpp"

namespace octane {

class Integrator {
 public:
  virtual ~Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// Short stable name for logs and tables ("rk4", "cvodes").
  virtual std::string_view name() const noexcept = 0;
  virtual int nx() const noexcept = 0;
  virtual int np() const noexcept = 0;
  /// Whether integrateWithSensitivities() is available (for RK4 and CVODES: the system has
  /// analytic Jacobians).
  virtual bool supportsSensitivities() const noexcept = 0;

  /// x holds x(t0) on entry and x(t1) on return (t1 >= t0); p has size np(). Does not allocate.
  /// Throws octane::Error on wrong sizes, non-finite input, t1 < t0 or an integration failure.
  virtual void integrate(double t0, double t1, VectorRef x, const VectorCRef& p) = 0;
  /// As integrate(), with S_x (nx x nx) and S_p (nx x np) of the integrator's map.
  virtual void integrateWithSensitivities(double t0, double t1, VectorRef x, const VectorCRef& p,
                                          MatrixRef S_x, MatrixRef S_p) = 0;

 protected:
  Integrator() = default;
};

/// Makes an integrator bound to `system` (which the integrator borrows: it must outlive it).
using IntegratorFactory = std::function<std::unique_ptr<Integrator>(OdeSystem& system)>;

}  // namespace octane
