#pragma once
/// @file
/// Fixed-step classic Runge-Kutta 4 over an OdeSystem, with exact sensitivities of the discrete
/// map: the four stages are differentiated with the system Jacobians, so S_x and S_p are the
/// derivatives of the RK4 result itself (not of the true flow). It is the reference that CVODES
/// sensitivities are checked against and a cheap, deterministic integrator for shooting.
///
/// @code
///   octane::Rk4Integrator rk4(system, {.substeps = 10});
///   rk4.integrate(t0, t1, x, p);                            // x: x(t0) in, x(t1) out
///   rk4.integrateWithSensitivities(t0, t1, x, p, S_x, S_p);
/// @endcode
/// Global error O(h^4) with h = (t1 - t0) / substeps. No adaptivity, no error estimate.
///
/// It implements octane::Integrator (octane/core/integrator.hpp); transcriptions take it as an
/// IntegratorFactory: `octane::rk4Integrator({.substeps = 4})`.

#include "octane/core/integrator.hpp"
#include "octane/core/ode.hpp"
#include "octane/core/types.hpp"

namespace octane {

struct Rk4Settings {
  int substeps = 1;  ///< RK4 steps per call (>= 1); h = (t1 - t0) / substeps
  /// Throws octane::Error naming the setting ("Rk4Settings.substeps: ...").
  void validate() const;
};

class Rk4Integrator final : public Integrator {
 public:
  /// Borrows system (it must outlive the integrator); allocates the whole workspace.
  explicit Rk4Integrator(OdeSystem& system, const Rk4Settings& settings = {});

  std::string_view name() const noexcept override { return "rk4"; }
  int nx() const noexcept override { return nx_; }
  int np() const noexcept override { return np_; }
  /// system.hasJacobians(): the stages are differentiated with the analytic Jacobians.
  bool supportsSensitivities() const noexcept override { return has_jacobians_; }
  const Rk4Settings& settings() const noexcept { return settings_; }

  /// x(t0) -> x(t1) with t1 >= t0. Does not allocate. Throws octane::Error on wrong sizes,
  /// non-finite input, t1 < t0, or a non-finite result (naming the substep time).
  void integrate(double t0, double t1, VectorRef x, const VectorCRef& p) override;
  /// As integrate(), with S_x = dx(t1)/dx(t0) (nx x nx) and S_p = dx(t1)/dp (nx x np) of the RK4
  /// map, all directions at once. Requires system.hasJacobians(). Does not allocate.
  void integrateWithSensitivities(double t0, double t1, VectorRef x, const VectorCRef& p,
                                  MatrixRef S_x, MatrixRef S_p) override;

  /// OdeSystem::rhs and OdeSystem::jacobians calls since construction.
  long rhsEvaluations() const noexcept { return rhs_evaluations_; }
  long jacobianEvaluations() const noexcept { return jacobian_evaluations_; }

 private:
  void checkArguments(double t0, double t1, const VectorCRef& x, const VectorCRef& p) const;
  void checkResult(double t, const VectorCRef& x) const;
  /// One stage with sensitivities: k = f(t, xs), dk = J_x Ss + [0 J_p].
  void stage(double t, const Vector& xs, const Matrix& Ss, Vector& k, Matrix& dk);

  OdeSystem* system_;
  Rk4Settings settings_;
  int nx_;
  int np_;
  bool has_jacobians_;
  Vector p_;
  Vector k1_, k2_, k3_, k4_, xs_;
  Matrix S_, Ss_, dk1_, dk2_, dk3_, dk4_;  // nx x (nx + np): x0 directions, then p
  Matrix J_x_, J_p_;
  long rhs_evaluations_ = 0;
  long jacobian_evaluations_ = 0;
};

/// A factory of Rk4Integrator with these settings, for transcriptions that take any integrator
/// (e.g. MultipleShootingNlp). Validates the settings now, so a bad one is an error before any
/// integrator is made.
IntegratorFactory rk4Integrator(Rk4Settings settings = {});

}  // namespace octane
