#include "octane/models/validation/goddard_rocket.hpp"

#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::models {

void GoddardRocketParameters::validate() const {
  requirePositive("Goddard rocket parameters: h0", h0);
  if (!std::isfinite(v0)) throw Error("Goddard rocket parameters: v0: expected a finite value");
  requirePositive("Goddard rocket parameters: m0", m0);
  requirePositive("Goddard rocket parameters: g0", g0);
  requirePositive("Goddard rocket parameters: T_c", T_c);
  requirePositive("Goddard rocket parameters: h_c", h_c);
  requirePositive("Goddard rocket parameters: v_c", v_c);
  requirePositive("Goddard rocket parameters: c", c);
  if (!(m_c > 0.0 && m_c <= 1.0)) {
    throw Error("Goddard rocket parameters: m_c: expected a value in (0, 1], got " +
                std::to_string(m_c));
  }
}

namespace {
const GoddardRocketParameters& validated(const GoddardRocketParameters& p) {
  p.validate();
  return p;
}
}  // namespace

GoddardRocket::GoddardRocket(const GoddardRocketParameters& parameters)
    : ContinuousDynamics("goddard rocket", 3, 1),
      parameters_(validated(parameters)),
      D_c_(parameters.dragCoefficient()) {
  setNames({"height", "velocity", "mass"}, {"thrust"});
}

void GoddardRocket::checkState(const VectorCRef& x) const {
  if (!(x[0] > 0.0)) {
    throw Error("goddard rocket: height x[0] must be > 0 (gravity ~ 1/h^2), got " +
                formatNumber(x[0]));
  }
  if (!(x[2] > 0.0)) {
    throw Error("goddard rocket: mass x[2] must be > 0, got " + formatNumber(x[2]));
  }
}

void GoddardRocket::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                           DynamicsData& d) const {
  checkState(x);
  const GoddardRocketParameters& q = parameters_;
  const double h = x[0], v = x[1], m = x[2], T = u[0];
  const double D = D_c_ * v * v * std::exp(-q.h_c * (h - q.h0) / q.h0);
  const double r = q.h0 / h;
  d.f << v, (T - D) / m - q.g0 * r * r, -T / q.c;
}

void GoddardRocket::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                               DynamicsData& d) const {
  doCalc(x, u, p, d);
  const GoddardRocketParameters& q = parameters_;
  const double h = x[0], v = x[1], m = x[2], T = u[0];
  const double e = std::exp(-q.h_c * (h - q.h0) / q.h0);
  const double D = D_c_ * v * v * e;
  d.fx.setZero();
  d.fx(0, 1) = 1.0;
  d.fx(1, 0) = (q.h_c / q.h0) * D / m + 2.0 * q.g0 * q.h0 * q.h0 / (h * h * h);
  d.fx(1, 1) = -2.0 * D_c_ * v * e / m;
  d.fx(1, 2) = -(T - D) / (m * m);
  d.fu << 0.0, 1.0 / m, -1.0 / q.c;
}

}  // namespace octane::models
