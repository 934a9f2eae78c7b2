// One plant step (dt = 10 ms, input held) of two systems, integrated by CVODE (BDF, rtol 1e-10,
// atol 1e-12, analytic Jacobian) and by fixed-step RK4 (one step), each without and with forward
// sensitivities for all nx + np directions. The counter "err" is the max error of the step
// against a reference (RK4 with 1000 substeps), so speed and accuracy are read together.

#include <benchmark/benchmark.h>

#include <cmath>

#include "octane/core/ode.hpp"
#include "octane/core/rk4.hpp"
#include "octane/solvers/sundials/cvode_integrator.hpp"

namespace {

using octane::MatrixRef;
using octane::Vector;
using octane::VectorCRef;
using octane::VectorRef;

// q' = v, v' = -omega^2 q + u, p = (u).
class Oscillator final : public octane::OdeSystem {
 public:
  int nx() const override { return 2; }
  int np() const override { return 1; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    xdot[0] = x[1];
    xdot[1] = -4.0 * x[0] + p[0];
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef&, const VectorCRef&, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x << 0.0, 1.0, -4.0, 0.0;
    J_p << 0.0, 1.0;
  }
  static Vector x0() { return (Vector(2) << 1.0, 0.5).finished(); }
  static Vector p0() { return (Vector(1) << 0.3).finished(); }
};

// Five pendulums coupled by springs, each with damping and its own torque input:
// x = (q_1..q_5, v_1..v_5), v_i' = -a sin(q_i) - k (2 q_i - q_{i-1} - q_{i+1}) - c v_i + u_i
// (free ends), p = (u_1..u_5). nx = 10, np = 5: 15 sensitivity directions.
class PendulumChain final : public octane::OdeSystem {
 public:
  static constexpr int n = 5;
  static constexpr double a = 9.81, k = 4.0, c = 0.2;
  int nx() const override { return 2 * n; }
  int np() const override { return n; }
  void rhs(double, const VectorCRef& x, const VectorCRef& p, VectorRef xdot) override {
    for (int i = 0; i < n; ++i) {
      const double left = i > 0 ? x[i - 1] : x[i];
      const double right = i + 1 < n ? x[i + 1] : x[i];
      xdot[i] = x[n + i];
      xdot[n + i] = -a * std::sin(x[i]) - k * (2.0 * x[i] - left - right) - c * x[n + i] + p[i];
    }
  }
  bool hasJacobians() const override { return true; }
  void jacobians(double, const VectorCRef& x, const VectorCRef&, MatrixRef J_x,
                 MatrixRef J_p) override {
    J_x.setZero();
    J_p.setZero();
    for (int i = 0; i < n; ++i) {
      J_x(i, n + i) = 1.0;
      double diag = -a * std::cos(x[i]) - 2.0 * k;
      if (i > 0) {
        J_x(n + i, i - 1) = k;
      } else {
        diag += k;  // free end: the missing neighbour is the pendulum itself
      }
      if (i + 1 < n) {
        J_x(n + i, i + 1) = k;
      } else {
        diag += k;
      }
      J_x(n + i, i) = diag;
      J_x(n + i, n + i) = -c;
      J_p(n + i, i) = 1.0;
    }
  }
  static Vector x0() {
    return (Vector(10) << 0.5, -0.3, 0.8, 0.1, -0.6, 0.0, 0.4, -0.2, 0.3, 0.1).finished();
  }
  static Vector p0() { return (Vector(5) << 0.1, -0.2, 0.0, 0.3, 0.05).finished(); }
};

constexpr double kDt = 0.01;

template <class System>
Vector reference() {
  System system;
  octane::Rk4Integrator fine(system, {.substeps = 1000});
  Vector x = System::x0();
  fine.integrate(0.0, kDt, x, System::p0());
  return x;
}

enum class Kind { CvodePlain, CvodeSensitivities, Rk4Plain, Rk4Sensitivities };

template <class System, Kind kind>
void BM_PlantStep(benchmark::State& state) {
  System system;
  octane::solvers::CvodeIntegrator cvode(system);
  octane::Rk4Integrator rk4(system);
  const Vector x0 = System::x0();
  const Vector p = System::p0();
  Vector x = x0;
  octane::Matrix S_x(system.nx(), system.nx()), S_p(system.nx(), system.np());
  for (auto _ : state) {
    x = x0;  // every iteration is the same step from the same state
    if constexpr (kind == Kind::CvodePlain) {
      cvode.integrate(0.0, kDt, x, p);
    } else if constexpr (kind == Kind::CvodeSensitivities) {
      cvode.integrateWithSensitivities(0.0, kDt, x, p, S_x, S_p);
    } else if constexpr (kind == Kind::Rk4Plain) {
      rk4.integrate(0.0, kDt, x, p);
    } else {
      rk4.integrateWithSensitivities(0.0, kDt, x, p, S_x, S_p);
    }
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(S_x.data());
    benchmark::ClobberMemory();
  }
  state.counters["err"] = (x - reference<System>()).template lpNorm<Eigen::Infinity>();
  if constexpr (kind == Kind::CvodePlain || kind == Kind::CvodeSensitivities) {
    const auto& s = cvode.stats();
    const double calls = static_cast<double>(s.calls);
    state.counters["steps"] = static_cast<double>(s.steps) / calls;
    state.counters["rhs"] = static_cast<double>(s.rhs_evaluations) / calls;
    state.counters["jac"] = static_cast<double>(s.jacobian_evaluations) / calls;
  }
}

BENCHMARK(BM_PlantStep<Oscillator, Kind::Rk4Plain>)->Name("Oscillator/Rk4");
BENCHMARK(BM_PlantStep<Oscillator, Kind::Rk4Sensitivities>)->Name("Oscillator/Rk4Sens");
BENCHMARK(BM_PlantStep<Oscillator, Kind::CvodePlain>)->Name("Oscillator/Cvode");
BENCHMARK(BM_PlantStep<Oscillator, Kind::CvodeSensitivities>)->Name("Oscillator/CvodeSens");
BENCHMARK(BM_PlantStep<PendulumChain, Kind::Rk4Plain>)->Name("Chain10/Rk4");
BENCHMARK(BM_PlantStep<PendulumChain, Kind::Rk4Sensitivities>)->Name("Chain10/Rk4Sens");
BENCHMARK(BM_PlantStep<PendulumChain, Kind::CvodePlain>)->Name("Chain10/Cvode");
BENCHMARK(BM_PlantStep<PendulumChain, Kind::CvodeSensitivities>)->Name("Chain10/CvodeSens");

}  // namespace

BENCHMARK_MAIN();
