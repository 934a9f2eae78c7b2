#pragma once
// Small plants and controllers for the harness tests: exact, allocation-free and fully known.

#include <stdexcept>

#include "octane/core/controller.hpp"
#include "octane/experiments/harness/plant.hpp"

namespace octane::experiments::test {

/// Exact zero-order-hold double integrator: x = (position, velocity), u = (force), mass 1.
class ExactDoubleIntegrator final : public Plant {
 public:
  ExactDoubleIntegrator()
      : Plant("exact double integrator", 2, 1, {"position", "velocity"}, {"force"}) {}
  int resets = 0;

 protected:
  void doReset(double, const VectorCRef&) override { ++resets; }
  void doStep(double, double dt, VectorRef x, const VectorCRef& u) override {
    x[0] += dt * x[1] + 0.5 * dt * dt * u[0];
    x[1] += dt * u[0];
  }
};

/// u = -k (x - x_ref) + u_ref. Reports `failure` with iterations = k mod 4 on every third step,
/// and throws on step `throw_at` (if >= 0).
class TestFeedback final : public Controller {
 public:
  explicit TestFeedback(double kp = 2.0, double kd = 3.0, int throw_at = -1)
      : Controller("test feedback", 2, 1),
        kp_(kp),
        kd_(kd),
        throw_at_(throw_at),
        x_ref_(2),
        u_ref_(1) {}
  int calls = 0;

 protected:
  void doReset(double, const VectorCRef&) override { calls = 0; }
  void doComputeInput(double t, const VectorCRef& x, const ReferenceTrajectory& reference,
                      VectorRef u, ControllerStats& stats) override {
    if (calls == throw_at_) throw std::runtime_error("test controller failure");
    reference.evaluate(t, x_ref_, u_ref_);
    u[0] = u_ref_[0] - kp_ * (x[0] - x_ref_[0]) - kd_ * (x[1] - x_ref_[1]);
    stats.iterations = calls % 4;
    stats.status = calls % 3 == 2 ? SolveStatus::MaxIterations : SolveStatus::Success;
    ++calls;
  }

 private:
  double kp_;
  double kd_;
  int throw_at_;
  Vector x_ref_;
  Vector u_ref_;
};

}  // namespace octane::experiments::test
