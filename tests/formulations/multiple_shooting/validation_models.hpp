#pragma once
// The COPS 3.0 validation problems (Dolan, More, Munson, "Benchmarking optimization software
// with COPS 3.0", ANL/MCS-TM-273, 2004) as octane models, plus a linear terminal cost.

#include <cmath>
#include <numbers>

#include "octane/core/cost.hpp"
#include "octane/core/dynamics.hpp"

namespace octane::testing {

/// Goddard rocket (COPS problem 10), scaled: x = (height h, velocity v, mass m), u = thrust T.
///   h' = v,  v' = (T - D(h, v)) / m - g(h),  m' = -T / c,
///   D = D_c v^2 exp(-h_c (h - h0) / h0),  g = g0 (h0 / h)^2.
class GoddardRocket final : public ContinuousDynamics {
 public:
  static constexpr double h0 = 1.0, v0 = 0.0, m0 = 1.0, g0 = 1.0;
  static constexpr double T_c = 3.5, h_c = 500.0, v_c = 620.0, m_c = 0.6;
  static constexpr double c = 0.5;            // 0.5 sqrt(g0 h0)
  static constexpr double m_f = m_c * m0;     // final mass
  static constexpr double D_c = 0.5 * v_c * m0 / g0;
  static constexpr double T_max = T_c * g0 * m0;

  GoddardRocket() : ContinuousDynamics("goddard rocket", 3, 1) {
    setNames({"height", "velocity", "mass"}, {"thrust"});
  }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
              DynamicsData& d) const override {
    const double h = x[0], v = x[1], m = x[2], T = u[0];
    const double D = D_c * v * v * std::exp(-h_c * (h - h0) / h0);
    d.f << v, (T - D) / m - g0 * (h0 / h) * (h0 / h), -T / c;
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    const double h = x[0], v = x[1], m = x[2], T = u[0];
    const double e = std::exp(-h_c * (h - h0) / h0);
    const double D = D_c * v * v * e;
    d.fx.setZero();
    d.fx(0, 1) = 1.0;
    d.fx(1, 0) = (h_c / h0) * D / m + 2.0 * g0 * h0 * h0 / (h * h * h);
    d.fx(1, 1) = -2.0 * D_c * v * e / m;
    d.fx(1, 2) = -(T - D) / (m * m);
    d.fu << 0.0, 1.0 / m, -1.0 / c;
  }
};

/// Robot arm (COPS problem 8): x = (rho, theta, phi, rho', theta', phi'), u in [-1, 1]^3,
///   L rho'' = u_rho,  I_theta theta'' = u_theta,  I_phi phi'' = u_phi,
///   I_phi = ((L - rho)^3 + rho^3) / 3,  I_theta = I_phi sin^2(phi),  L = 5.
class RobotArm final : public ContinuousDynamics {
 public:
  static constexpr double L = 5.0;

  RobotArm() : ContinuousDynamics("robot arm", 6, 3) {
    setNames({"rho", "theta", "phi", "rho rate", "theta rate", "phi rate"},
             {"u_rho", "u_theta", "u_phi"});
  }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
              DynamicsData& d) const override {
    const double rho = x[0], phi = x[2];
    const double I = (std::pow(L - rho, 3) + std::pow(rho, 3)) / 3.0;
    const double s = std::sin(phi);
    d.f << x[3], x[4], x[5], u[0] / L, u[1] / (I * s * s), u[2] / I;
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override {
    doCalc(x, u, p, d);
    const double rho = x[0], phi = x[2];
    const double I = (std::pow(L - rho, 3) + std::pow(rho, 3)) / 3.0;
    const double dI = rho * rho - (L - rho) * (L - rho);
    const double s = std::sin(phi), c = std::cos(phi);
    d.fx.setZero();
    d.fx(0, 3) = d.fx(1, 4) = d.fx(2, 5) = 1.0;
    d.fx(4, 0) = -u[1] * dI / (I * I * s * s);
    d.fx(4, 2) = -2.0 * u[1] * c / (I * s * s * s);
    d.fx(5, 0) = -u[2] * dI / (I * I);
    d.fu.setZero();
    d.fu(3, 0) = 1.0 / L;
    d.fu(4, 1) = 1.0 / (I * s * s);
    d.fu(5, 2) = 1.0 / I;
  }
};

/// c^T x (a terminal cost for "maximise the final height": c = -e_h).
class LinearStateCost final : public CostTerm {
 public:
  LinearStateCost(std::string name, Vector c, int nu)
      : CostTerm(std::move(name), static_cast<int>(c.size()), nu), c_(std::move(c)) {}
  bool dependsOnInput() const override { return false; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef&, const VectorCRef&, const VectorCRef&,
              CostData& d) const override {
    d.value = c_.dot(x);
  }
  void doCalcDiff(const VectorCRef& x, const VectorCRef&, const VectorCRef&, const VectorCRef&,
                  CostData& d) const override {
    d.value = c_.dot(x);
    d.lx = c_;
    d.lu.setZero();
    d.lxx.setZero();
    d.luu.setZero();
    d.lux.setZero();
  }

 private:
  Vector c_;
};

}  // namespace octane::testing
