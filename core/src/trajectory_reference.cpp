#include "octane/core/trajectory_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include <Eigen/QR>

#include "octane/core/error.hpp"

namespace octane {

namespace {

/// A writable vector of size 0: "skip this derivative".
Eigen::Map<Vector> none() { return Eigen::Map<Vector>(nullptr, 0); }

}  // namespace

void TimeSignal::evaluate(double t, VectorRef value) const { evaluate(t, value, none(), none()); }

std::string_view toString(Interpolation method) {
  switch (method) {
    case Interpolation::Linear:
      return "linear";
    case Interpolation::CubicHermite:
      return "cubic_hermite";
    case Interpolation::MinimumJerk:
      return "minimum_jerk";
    case Interpolation::ZeroOrderHold:
      return "zero_order_hold";
  }
  return "unknown";
}

KnotInterpolant::KnotInterpolant(Vector times, Matrix values, Interpolation method, Matrix slopes)
    : times_(std::move(times)),
      values_(std::move(values)),
      slopes_(std::move(slopes)),
      method_(method) {
  const Eigen::Index n = times_.size();
  if (n < 1) throw Error("knot interpolant: expected at least one knot time");
  requireFinite("knot interpolant: times", times_);
  for (Eigen::Index k = 1; k < n; ++k) {
    if (!(times_[k] > times_[k - 1])) {
      throw Error("knot interpolant: expected strictly increasing times, got t[" +
                  std::to_string(k - 1) + "] = " + formatNumber(times_[k - 1]) + " and t[" +
                  std::to_string(k) + "] = " + formatNumber(times_[k]));
    }
  }
  if (values_.cols() != n) {
    throw Error("knot interpolant: expected one column of values per knot (" + std::to_string(n) +
                "), got " + std::to_string(values_.cols()));
  }
  requireFinite("knot interpolant: values", values_);
  if (method_ != Interpolation::CubicHermite) {
    if (slopes_.size() > 0) {
      throw Error("knot interpolant: slopes are for cubic_hermite only, not " +
                  std::string(toString(method_)));
    }
    return;
  }
  if (slopes_.size() == 0) {
    slopes_ = Matrix::Zero(values_.rows(), n);
    for (Eigen::Index k = 1; k + 1 < n; ++k) {
      slopes_.col(k) = (values_.col(k + 1) - values_.col(k - 1)) / (times_[k + 1] - times_[k - 1]);
    }
  } else {
    requireShape("knot interpolant: slopes", slopes_, values_.rows(), n);
    requireFinite("knot interpolant: slopes", slopes_);
  }
}

void KnotInterpolant::evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const {
  const Eigen::Index n = times_.size();
  const bool first = d1.size() > 0;
  const bool second = d2.size() > 0;
  if (method_ == Interpolation::ZeroOrderHold && n > 1) {
    // A time a rounding error before a knot (k dt computed by a loop) belongs to the knot's
    // interval: held values jump there, so the slip would be a whole interval.
    const double* begin = times_.data();
    const Eigen::Index k = std::upper_bound(begin, begin + n, t) - begin;  // first knot > t
    const bool next = k < n && times_[k] - t <= 1e-9 * (times_[k] - times_[k - (k > 0 ? 1 : 0)]);
    const Eigen::Index j = std::clamp<Eigen::Index>(next ? k : k - 1, 0, n - 1);
    value = values_.col(j);
    if (first) d1.setZero();
    if (second) d2.setZero();
    return;
  }
  if (n == 1 || !(t > times_[0]) || t >= times_[n - 1]) {
    // Held before the first and after the last knot (a NaN time holds the first).
    value = t >= times_[n - 1] ? values_.col(n - 1) : values_.col(0);
    if (first) d1.setZero();
    if (second) d2.setZero();
    return;
  }
  // The segment k with t_k <= t < t_{k+1}.
  const double* begin = times_.data();
  const Eigen::Index k = std::upper_bound(begin, begin + n, t) - begin - 1;
  const double h = times_[k + 1] - times_[k];
  const double s = (t - times_[k]) / h;
  const auto a = values_.col(k);
  const auto b = values_.col(k + 1);
  switch (method_) {
    case Interpolation::Linear:
      value = a + s * (b - a);
      if (first) d1 = (b - a) / h;
      if (second) d2.setZero();
      return;
    case Interpolation::ZeroOrderHold:
      value = a;
      if (first) d1.setZero();
      if (second) d2.setZero();
      return;
    case Interpolation::MinimumJerk: {
      const double s2 = s * s;
      const double s3 = s2 * s;
      value = a + (s3 * (10.0 - 15.0 * s + 6.0 * s2)) * (b - a);
      if (first) d1 = (s2 * (30.0 - 60.0 * s + 30.0 * s2) / h) * (b - a);
      if (second) d2 = (s * (60.0 - 180.0 * s + 120.0 * s2) / (h * h)) * (b - a);
      return;
    }
    case Interpolation::CubicHermite: {
      const auto ma = slopes_.col(k);
      const auto mb = slopes_.col(k + 1);
      const double s2 = s * s;
      const double s3 = s2 * s;
      const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
      const double h10 = s3 - 2.0 * s2 + s;
      const double h01 = -2.0 * s3 + 3.0 * s2;
      const double h11 = s3 - s2;
      value = h00 * a + (h10 * h) * ma + h01 * b + (h11 * h) * mb;
      if (first) {
        const double g00 = (6.0 * s2 - 6.0 * s) / h;
        const double g10 = 3.0 * s2 - 4.0 * s + 1.0;
        const double g11 = 3.0 * s2 - 2.0 * s;
        d1 = g00 * (a - b) + g10 * ma + g11 * mb;
      }
      if (second) {
        const double c00 = (12.0 * s - 6.0) / (h * h);
        const double c10 = (6.0 * s - 4.0) / h;
        const double c11 = (6.0 * s - 2.0) / h;
        d2 = c00 * (a - b) + c10 * ma + c11 * mb;
      }
      return;
    }
  }
}

StepSignal::StepSignal(Vector before, Vector after, Vector times)
    : before_(std::move(before)), after_(std::move(after)), times_(std::move(times)) {
  requireSize("step signal: after", after_.size(), before_.size());
  requireSize("step signal: times", times_.size(), before_.size());
  requireFinite("step signal: before", before_);
  requireFinite("step signal: after", after_);
  requireFinite("step signal: times", times_);
}

void StepSignal::evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const {
  for (Eigen::Index i = 0; i < before_.size(); ++i) {
    value[i] = t >= times_[i] ? after_[i] : before_[i];
  }
  if (d1.size() > 0) d1.setZero();
  if (d2.size() > 0) d2.setZero();
}

SinusoidSignal::SinusoidSignal(Vector offset, Vector amplitude, Vector frequency, Vector phase)
    : offset_(std::move(offset)), amplitude_(std::move(amplitude)), phase_(std::move(phase)) {
  requireSize("sinusoid signal: amplitude", amplitude_.size(), offset_.size());
  requireSize("sinusoid signal: frequency", frequency.size(), offset_.size());
  requireSize("sinusoid signal: phase", phase_.size(), offset_.size());
  requireFinite("sinusoid signal: offset", offset_);
  requireFinite("sinusoid signal: amplitude", amplitude_);
  requireFinite("sinusoid signal: frequency", frequency);
  requireFinite("sinusoid signal: phase", phase_);
  if ((frequency.array() < 0.0).any()) {
    throw Error("sinusoid signal: expected frequencies >= 0 (Hz)");
  }
  omega_ = 2.0 * std::numbers::pi * frequency;
}

void SinusoidSignal::evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const {
  for (Eigen::Index i = 0; i < offset_.size(); ++i) {
    const double angle = omega_[i] * t + phase_[i];
    const double s = std::sin(angle);
    value[i] = offset_[i] + amplitude_[i] * s;
    if (d1.size() > 0) d1[i] = amplitude_[i] * omega_[i] * std::cos(angle);
    if (d2.size() > 0) d2[i] = -amplitude_[i] * omega_[i] * omega_[i] * s;
  }
}

SignalReference::SignalReference(std::shared_ptr<const TimeSignal> states, Velocities velocities,
                                 int nx, int nu, std::shared_ptr<const TimeSignal> inputs)
    : states_(std::move(states)),
      inputs_(std::move(inputs)),
      velocities_(velocities),
      nx_(nx),
      nu_(nu) {
  if (!states_) throw Error("signal reference: no state signal");
  if (nx < 0 || nu < 0) throw Error("signal reference: negative sizes");
  if (velocities_ == Velocities::Derived) {
    if (nx % 2 != 0) {
      throw Error(
          "signal reference: derived velocities need a state (q, dq/dt) of even size, "
          "the model has " +
          std::to_string(nx) + " states");
    }
    requireSize("signal reference: positions signal (nx / 2)", states_->size(), nx / 2);
    scratch_ = Vector::Zero(nx / 2);
  } else {
    requireSize("signal reference: state signal", states_->size(), nx);
  }
  if (inputs_) requireSize("signal reference: input signal", inputs_->size(), nu);
}

void SignalReference::evaluate(double t, VectorRef x_ref, VectorRef u_ref) const {
  if (velocities_ == Velocities::Derived) {
    const int m = nx_ / 2;
    states_->evaluate(t, x_ref.head(m), x_ref.tail(m), none());
  } else {
    states_->evaluate(t, x_ref, none(), none());
  }
  if (inputs_) {
    inputs_->evaluate(t, u_ref, none(), none());
  } else {
    u_ref.setZero();
  }
}

void SignalReference::evaluateState(double t, VectorRef x_ref, VectorRef xdot_ref) const {
  if (velocities_ == Velocities::Derived) {
    const int m = nx_ / 2;
    states_->evaluate(t, x_ref.head(m), x_ref.tail(m), scratch_);
    xdot_ref.head(m) = x_ref.tail(m);
    xdot_ref.tail(m) = scratch_;
  } else {
    states_->evaluate(t, x_ref, xdot_ref, none());
  }
}

Vector uniformGrid(double t0, double t1, double step, int max_points) {
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 > t0)) {
    throw Error("uniform grid: expected finite t0 < t1, got " + formatNumber(t0) + ", " +
                formatNumber(t1));
  }
  requirePositive("uniform grid: step", step);
  if (max_points < 2) throw Error("uniform grid: expected max_points >= 2");
  const double intervals = std::ceil((t1 - t0) / step - 1e-9);
  const int n = static_cast<int>(std::min<double>(intervals, max_points - 1)) + 1;
  return Vector::LinSpaced(std::max(n, 2), t0, t1);
}

std::shared_ptr<KnotInterpolant> inverseDynamicsInputs(const ContinuousDynamics& model,
                                                       const SignalReference& reference,
                                                       const Vector& grid,
                                                       const InverseDynamicsSettings& settings) {
  const int nx = model.nx();
  const int nu = model.nu();
  requireSize("inverse dynamics: reference nx", reference.nx(), nx);
  requireSize("inverse dynamics: reference nu", reference.nu(), nu);
  if (settings.max_iterations < 1) throw Error("inverse dynamics: expected max_iterations >= 1");
  requirePositive("inverse dynamics: tolerance", settings.tolerance);
  auto ws = model.makeWorkspace();
  Vector x(nx), xdot(nx), u = Vector::Zero(nu), r(nx), trial(nu);
  Matrix U(nu, grid.size());
  for (Eigen::Index i = 0; i < grid.size(); ++i) {
    reference.evaluateState(grid[i], x, xdot);
    for (int it = 0; it < settings.max_iterations && nu > 0; ++it) {
      model.calcDiff(x, u, *ws);
      r = ws->f - xdot;
      const double cost = r.squaredNorm();
      if (!std::isfinite(cost) || !ws->fu.allFinite()) {
        throw Error("inverse dynamics: model '" + model.name() +
                    "' returned a non-finite value at t = " + formatNumber(grid[i]));
      }
      const Vector du = ws->fu.completeOrthogonalDecomposition().solve(-r);
      // Damped: halve the step until the residual does not grow (exact in one step for a model
      // affine in u).
      double step = 1.0;
      for (int back = 0; back < 30; ++back, step *= 0.5) {
        trial = u + step * du;
        model.calc(x, trial, *ws);
        if ((ws->f - xdot).squaredNorm() <= cost) break;
      }
      u = trial;
      if (step * du.norm() <= settings.tolerance * (1.0 + u.norm())) break;
    }
    U.col(i) = u;
  }
  return std::make_shared<KnotInterpolant>(grid, U, settings.interpolation);
}

}  // namespace octane
