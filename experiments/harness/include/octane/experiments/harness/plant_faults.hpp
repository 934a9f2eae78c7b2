#pragma once
/// @file
/// Faults between a controller and its plant, for robustness studies on any model: actuators lost,
/// stuck or with reduced limits from a time on, sensor noise and bias on the state the controller
/// measures, and computational delay (the new input applied some time into the sample, the
/// previous one held until then). FaultyPlant wraps any Plant and adds them; a plant whose
/// parameters differ from the controller's model is a SimulatedPlant on another model instance
/// (the experiment file's [plant.model], docs/experiments.md).
/// @code
///   experiments::ActuatorFault stuck;
///   stuck.kind = experiments::ActuatorFault::Kind::Stuck;   // input 0, from t = 2 s
///   stuck.time = 2.0;
///   experiments::PlantFaults faults;
///   faults.actuators.push_back(stuck);
///   faults.noise_std = Vector::Constant(model.nx(), 1e-3);
///   faults.seed = 7;
///   faults.latency = 0.004;                          // s, within each 0.01 s sample
///   experiments::SimulatedPlant nominal(model);
///   experiments::FaultyPlant plant(nominal, faults);
/// @endcode

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "octane/experiments/harness/plant.hpp"

namespace octane::experiments {

/// One actuator's fault, active for t >= time.
struct ActuatorFault {
  enum class Kind {
    Lost,   ///< the actuator delivers nothing: applied input 0
    Stuck,  ///< the applied input is frozen at `value`, or at the value applied just before `time`
    Limit,  ///< the saturation limits become [lower, upper], or the nominal limits times `scale`
  };
  Kind kind = Kind::Lost;
  int input = 0;                ///< index of the input, 0..nu-1
  double time = 0.0;            ///< s, the fault is active from this time on
  std::optional<double> value;  ///< Stuck: the held value (default: the last applied value)
  double scale = 1.0;           ///< Limit: factor on the nominal limits, (0, 1] narrows them
  std::optional<double> lower;  ///< Limit: explicit lower limit (overrides scale's)
  std::optional<double> upper;  ///< Limit: explicit upper limit (overrides scale's)
};

/// Short stable name ("lost", "stuck", "limit").
const char* toString(ActuatorFault::Kind kind) noexcept;

/// When the input computed at t_k reaches the actuators.
enum class DelayMode {
  Fixed,        ///< after `latency` seconds (0: at once, the fault-free plant)
  ComputeTime,  ///< after the controller's measured compute time (Plant::noteComputeTime)
};

struct PlantFaults {
  std::vector<ActuatorFault> actuators;
  Vector noise_std;        ///< size nx or empty: std. deviation of Gaussian noise per state entry
  Vector bias;             ///< size nx or empty: constant offset per state entry
  std::uint64_t seed = 0;  ///< of the noise; the same seed gives the same noise every run
  DelayMode delay = DelayMode::Fixed;
  /// s, DelayMode::Fixed. A latency (or compute time) >= dt is a whole-sample delay: the previous
  /// input acts over the whole sample and the new one over the next.
  double latency = 0.0;

  /// True when any fault is configured (an empty PlantFaults changes nothing).
  bool any() const noexcept;
  /// Throws octane::Error naming the field: inputs in 0..nu-1, times finite and >= 0, scale > 0,
  /// lower <= upper, noise_std (>= 0) and bias finite of size nx or empty, latency finite >= 0.
  /// A Limit fault by `scale` on an input needs finite nominal limits (size nu or empty).
  void validate(int nx, int nu, const Vector& nominal_lower = Vector(),
                const Vector& nominal_upper = Vector()) const;
};

/// A plant with faults added to another one (which it borrows; it must outlive this one). With an
/// empty PlantFaults it behaves exactly like the inner plant (bit for bit). Inputs pass the inner
/// plant's own saturation first, then the actuator faults. Its applied input is the one that acts
/// after the latency (the new input). Allocation-free after construction.
class FaultyPlant final : public Plant {
 public:
  /// nominal_lower/upper: the actuators' limits (size nu, +-inf for none; may be empty when no
  /// Limit fault scales them). Throws octane::Error when the faults do not validate.
  FaultyPlant(Plant& inner, PlantFaults faults, Vector nominal_lower = Vector(),
              Vector nominal_upper = Vector());

  const PlantFaults& faults() const noexcept { return faults_; }
  Plant& inner() noexcept { return *inner_; }

 protected:
  void doReset(double t0, const VectorCRef& x0) override;
  void doStep(double t, double dt, VectorRef x, const VectorCRef& u) override;
  void doAppliedInput(double t, const VectorCRef& u, VectorRef applied) const override;
  void doMeasure(double t, const VectorCRef& x, VectorRef measured) override;
  void doNoteComputeTime(double seconds) override { compute_time_ = seconds; }

 private:
  // The actuator faults at time t on an input that passed the inner saturation (in place).
  void applyActuatorFaults(double t, VectorRef applied) const;

  Plant* inner_;
  PlantFaults faults_;
  Vector lower_;  // per fault: the limits of a Limit fault (resolved at construction)
  Vector upper_;
  Vector stuck_;  // per fault: the held value of a Stuck fault once latched
  std::vector<char> latched_;
  Vector
      previous_;  // the input applied over the end of the previous sample (zero before the first)
  bool has_previous_ = false;
  Vector applied_;  // the new input after saturation and faults
  double compute_time_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace octane::experiments
