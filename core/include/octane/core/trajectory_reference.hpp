#pragma once
/// @file
/// Time-varying references for any model: signals of time (knots interpolated piecewise, steps,
/// sinusoids) with their first two derivatives, a reference built from a state signal and an
/// input signal, and the inverse-dynamics feed-forward of a state reference. Everything is sized
/// and checked at construction; evaluating never allocates (the control loop queries the
/// reference at every sample and over every prediction horizon).
///
/// @code
///   Vector times(3);  times << 0.0, 1.0, 2.0;
///   Matrix q(1, 3);   q << 0.0, 1.0, 0.0;          // positions of a double integrator
///   auto signal = std::make_shared<KnotInterpolant>(times, q, Interpolation::MinimumJerk);
///   SignalReference reference(signal, Velocities::Derived, 2, 1);  // x = (q, dq/dt), u zero
///   auto u = inverseDynamicsInputs(model, reference, uniformGrid(0.0, 2.0, 0.01));
///   SignalReference with_feed_forward(signal, Velocities::Derived, 2, 1, u);
/// @endcode

#include <memory>
#include <string_view>

#include "octane/core/dynamics.hpp"
#include "octane/core/reference.hpp"
#include "octane/core/types.hpp"

namespace octane {

/// A vector-valued function of time with its first and second derivatives.
class TimeSignal {
 public:
  virtual ~TimeSignal() = default;
  virtual int size() const = 0;
  /// The value at t, and its first and second time derivatives into d1 and d2 unless they have
  /// size 0 (then they are skipped). Must not allocate.
  virtual void evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const = 0;
  /// The value only.
  void evaluate(double t, VectorRef value) const;
};

/// How a KnotInterpolant joins its knots, segment by segment.
enum class Interpolation {
  /// Straight lines: exact at the knots, first derivative constant per segment.
  Linear,
  /// Cubic Hermite: the value and the slope given at every knot; by default the slopes are
  /// Catmull-Rom's (v_{k+1} - v_{k-1}) / (t_{k+1} - t_{k-1}) at interior knots and zero at the
  /// first and last knot, so the held ends join with a continuous derivative. Reproduces any
  /// cubic given its slopes.
  CubicHermite,
  /// Minimum jerk: per segment the quintic from v_k to v_{k+1} with zero first and second
  /// derivative at both ends, v_k + (v_{k+1} - v_k) (10 s^3 - 15 s^4 + 6 s^5), s in [0, 1].
  MinimumJerk,
  /// Zero-order hold: v_k over [t_k, t_{k+1}) (e.g. the held inputs of a discrete plan).
  ZeroOrderHold,
};
/// "linear", "cubic_hermite", "minimum_jerk", "zero_order_hold".
std::string_view toString(Interpolation method);

/// Values at strictly increasing times t_0 < ... < t_K, interpolated by segment; the first value is
/// held before t_0 and the last after t_K (derivatives zero there). At an interior knot the
/// derivatives are those of the segment that starts there.
class KnotInterpolant final : public TimeSignal {
 public:
  /// values: one column per knot (m x (K + 1)); slopes (CubicHermite only, same shape): the
  /// first derivatives at the knots, empty for the default rule above. Throws octane::Error for
  /// no knot, times not finite and strictly increasing, non-finite values or slopes, or a
  /// size mismatch.
  KnotInterpolant(Vector times, Matrix values, Interpolation method, Matrix slopes = Matrix());

  int size() const override { return static_cast<int>(values_.rows()); }
  int knots() const noexcept { return static_cast<int>(times_.size()); }
  const Vector& times() const noexcept { return times_; }
  const Matrix& values() const noexcept { return values_; }
  /// The knot slopes in use (CubicHermite; empty otherwise).
  const Matrix& slopes() const noexcept { return slopes_; }
  Interpolation method() const noexcept { return method_; }

  using TimeSignal::evaluate;
  void evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const override;

 private:
  Vector times_;
  Matrix values_;
  Matrix slopes_;
  Interpolation method_;
};

/// Entry i is before[i] for t < times[i] and after[i] from times[i] on (derivatives zero).
class StepSignal final : public TimeSignal {
 public:
  /// Sizes equal and entries finite, else octane::Error.
  StepSignal(Vector before, Vector after, Vector times);
  int size() const override { return static_cast<int>(before_.size()); }
  using TimeSignal::evaluate;
  void evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const override;
  const Vector& times() const noexcept { return times_; }

 private:
  Vector before_, after_, times_;
};

/// Entry i is offset[i] + amplitude[i] sin(2 pi frequency[i] t + phase[i]) (frequency in Hz,
/// phase in rad).
class SinusoidSignal final : public TimeSignal {
 public:
  /// Sizes equal and entries finite, frequencies >= 0, else octane::Error.
  SinusoidSignal(Vector offset, Vector amplitude, Vector frequency, Vector phase);
  int size() const override { return static_cast<int>(offset_.size()); }
  using TimeSignal::evaluate;
  void evaluate(double t, VectorRef value, VectorRef d1, VectorRef d2) const override;

 private:
  Vector offset_, amplitude_, omega_, phase_;
};

/// How a state signal fills the model's state.
enum class Velocities {
  /// The signal is the whole state (nx entries); every entry follows its own signal.
  Given,
  /// The signal gives the positions q (nx / 2 entries) of a model whose state is x = (q, dq/dt)
  /// (the double integrator, the cart-pole, every URDF robot): the velocities are the signal's
  /// first derivative, so the reference is consistent.
  Derived,
};

/// x_ref(t) from a state signal (Velocities), u_ref(t) from an input signal (the feed-forward),
/// or zero without one.
class SignalReference final : public ReferenceTrajectory {
 public:
  /// Throws octane::Error when the state signal's size does not fit nx (Given: nx; Derived: nx /
  /// 2 with nx even) or the input signal's is not nu.
  SignalReference(std::shared_ptr<const TimeSignal> states, Velocities velocities, int nx, int nu,
                  std::shared_ptr<const TimeSignal> inputs = nullptr);

  int nx() const override { return nx_; }
  int nu() const override { return nu_; }
  void evaluate(double t, VectorRef x_ref, VectorRef u_ref) const override;
  /// x_ref(t) and its time derivative (sizes nx). Does not allocate.
  void evaluateState(double t, VectorRef x_ref, VectorRef xdot_ref) const;

  const TimeSignal& states() const noexcept { return *states_; }
  const TimeSignal* inputs() const noexcept { return inputs_.get(); }
  Velocities velocities() const noexcept { return velocities_; }

 private:
  std::shared_ptr<const TimeSignal> states_;
  std::shared_ptr<const TimeSignal> inputs_;
  Velocities velocities_;
  int nx_;
  int nu_;
  mutable Vector scratch_;  // second derivatives of the positions (Derived)
};

/// n equally spaced times from t0 to t1 (t1 > t0) with spacing at most `step`; n <= max_points
/// (the spacing grows beyond `step` when it would not fit).
Vector uniformGrid(double t0, double t1, double step, int max_points = 100000);

struct InverseDynamicsSettings {
  int max_iterations = 50;                              ///< Gauss-Newton steps per grid point
  double tolerance = 1e-12;                             ///< stop when |du| <= tolerance (1 + |u|)
  Interpolation interpolation = Interpolation::Linear;  ///< between the grid points
};

/// The feed-forward of a state reference: at every grid time the input u minimising
/// |f(x_ref(t), u) - xdot_ref(t)| (least squares, minimum norm where the model's input
/// Jacobian is rank-deficient), by damped Gauss-Newton on the model's Jacobian fu, each point
/// started from the previous one's solution (zero at the first). For a reference the model can
/// follow exactly (a fully actuated robot) this is its inverse dynamics, with gravity
/// compensation at rest; for an underactuated one the closest input in that sense. Interpolated
/// between the grid times (held outside them). Throws octane::Error when the model returns a
/// non-finite value at some time.
std::shared_ptr<KnotInterpolant> inverseDynamicsInputs(
    const ContinuousDynamics& model, const SignalReference& reference, const Vector& grid,
    const InverseDynamicsSettings& settings = {});

}  // namespace octane
