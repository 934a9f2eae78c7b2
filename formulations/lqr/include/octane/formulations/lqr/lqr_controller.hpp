#pragma once
/// @file
/// Linear-quadratic regulator around an operating point: the dynamics are linearised at
/// (x_op, u_op), discretised exactly by zero-order hold over the problem's dt, and the
/// stage cost's Hessian there (with the references at the operating point) gives (Q, R, S). The
/// control law is u = u_ref(t) - K (x - x_ref(t)), clipped to the problem's input bounds (its
/// InputBounds stage constraints) unless LqrSettings::saturate is off: an actuator cannot deliver
/// more than its limit, and the experiment files' `lqr` type (clip_to_limits) does the same.

#include "octane/core/controller.hpp"
#include "octane/core/problem.hpp"
#include "octane/solvers/riccati/riccati.hpp"

namespace octane::formulations {

struct LqrSettings {
  /// true: gain from the infinite-horizon DARE; false: K_0 of the finite-horizon recursion over
  /// the problem's N stages with the terminal cost's Hessian as P_N (receding horizon).
  bool infinite_horizon = true;
  solvers::DareSettings dare;
  /// Largest |f(x_ref(0), u_ref(0))| accepted as an equilibrium.
  double equilibrium_tolerance = 1e-9;
  /// Clip u to the box of the problem's InputBounds stage constraints (their intersection when
  /// there are several). No effect on a problem without input bounds.
  bool saturate = true;
  void validate() const;
};

class LqrController final : public Controller {
 public:
  /// x_op (size nx) and u_op (size nu) must be an equilibrium of the problem's model. Throws
  /// octane::Error when the problem or the operating point is invalid or the Riccati solve fails.
  LqrController(const OptimalControlProblem& problem, const VectorCRef& x_op,
                const VectorCRef& u_op, LqrSettings settings = {}, std::string name = "LQR");

  const Matrix& gain() const noexcept { return K_; }
  const Matrix& costToGo() const noexcept { return P_; }
  /// The discrete-time model the gain was computed for.
  const Matrix& Ad() const noexcept { return Ad_; }
  const Matrix& Bd() const noexcept { return Bd_; }
  /// The box u is clipped to (size nu, +-inf where unbounded; all infinite when saturate is off
  /// or the problem has no input bounds).
  const Vector& inputLower() const noexcept { return u_lower_; }
  const Vector& inputUpper() const noexcept { return u_upper_; }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override;

 private:
  Matrix Ad_;
  Matrix Bd_;
  Matrix K_;
  Matrix P_;
  Vector x_ref_;
  Vector u_ref_;
  Vector dx_;
  Vector u_lower_;
  Vector u_upper_;
  bool clip_ = false;
};

}  // namespace octane::formulations
