#pragma once
/// @file
/// Goddard rocket, the COPS 3.0 validation problem 10 (Dolan, More, Munson, "Benchmarking
/// optimization software with COPS 3.0", ANL/MCS-TM-273, 2004), in COPS's scaled units.
///
/// State x = (height h, velocity v, mass m), input u = (thrust T), no model parameters (np = 0):
/// @code
///   h' = v,   v' = (T - D(h, v)) / m - g(h),   m' = -T / c,
///   D(h, v) = D_c v^2 exp(-h_c (h - h0) / h0),   g(h) = g0 (h0 / h)^2,
/// @endcode
/// with D_c = 0.5 v_c m0 / g0. The validation problem maximises h(t_f) with t_f free,
/// 0 <= T <= T_max = T_c g0 m0, h >= h0, m_f <= m <= m0 and m(t_f) = m_f = m_c m0; COPS reports
/// h(t_f) = 1.01283 at nh = 400 (tests/formulations/multiple_shooting, examples/goddard_rocket).
/// A state with h <= 0 or m <= 0 (where gravity or the acceleration are undefined) raises
/// octane::Error.

#include "octane/core/dynamics.hpp"

namespace octane::models {

/// COPS's constants, scaled so that h0 = m0 = g0 = 1.
struct GoddardRocketParameters {
  double h0 = 1.0;     ///< initial height (> 0)
  double v0 = 0.0;     ///< initial velocity (finite)
  double m0 = 1.0;     ///< initial mass (> 0)
  double g0 = 1.0;     ///< gravity at h0 (> 0)
  double T_c = 3.5;    ///< maximal thrust in units of the initial weight (> 0)
  double h_c = 500.0;  ///< drag decay with height (> 0)
  double v_c = 620.0;  ///< drag scale (> 0)
  double m_c = 0.6;    ///< final mass as a fraction of m0 (in (0, 1])
  double c = 0.5;      ///< exhaust velocity, 0.5 sqrt(g0 h0) (> 0)

  /// Throws octane::Error naming the offending field.
  void validate() const;
  double finalMass() const { return m_c * m0; }
  double maxThrust() const { return T_c * g0 * m0; }
  double dragCoefficient() const { return 0.5 * v_c * m0 / g0; }
};

class GoddardRocket final : public ContinuousDynamics {
 public:
  /// Throws octane::Error when the parameters fail validate().
  explicit GoddardRocket(const GoddardRocketParameters& parameters = {});
  const GoddardRocketParameters& parameters() const noexcept { return parameters_; }

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override;

 private:
  void checkState(const VectorCRef& x) const;

  GoddardRocketParameters parameters_;
  double D_c_;
};

}  // namespace octane::models
