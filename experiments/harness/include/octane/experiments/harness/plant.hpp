#pragma once
/// @file
/// What the closed-loop runner drives: a plant that advances its state over one sample with the
/// input held. The production plant is SimulatedPlant (a model integrated by the plant
/// simulator); tests and later experiments may supply their own (a recorded system, a MuJoCo
/// scene).

#include <string>
#include <vector>

#include "octane/core/types.hpp"

namespace octane::experiments {

class Plant {
 public:
  virtual ~Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  const std::string& name() const noexcept { return name_; }
  int nx() const noexcept { return nx_; }
  int nu() const noexcept { return nu_; }
  /// Names of the state and input entries, used for file headers and tables.
  const std::vector<std::string>& stateNames() const noexcept { return state_names_; }
  const std::vector<std::string>& inputNames() const noexcept { return input_names_; }

  /// Called once before a run (restarts integrators, clears internal state).
  void reset(double t0, const VectorCRef& x0);
  /// Advances x from t to t + dt with u held (x is overwritten). Checks sizes and that the result
  /// is finite (octane::Error naming the plant and the time otherwise). Does not allocate.
  void step(double t, double dt, VectorRef x, const VectorCRef& u);
  /// The input the actuators apply when u is commanded at time t: u itself unless the plant
  /// saturates it (SimulatedPlant::setInputSaturation). The closed loop records it beside the
  /// commanded input. Does not allocate.
  void appliedInput(double t, const VectorCRef& u, VectorRef applied) const;
  /// What the controller measures at time t when the plant's true state is x: x itself unless
  /// the plant adds sensor faults (FaultyPlant: noise, bias). Does not allocate.
  void measure(double t, const VectorCRef& x, VectorRef measured);
  /// Tells the plant how long (wall clock, seconds) the controller took for the input it is about
  /// to receive; a plant that models computational delay applies the input that much later.
  /// Ignored by default. Does not allocate.
  void noteComputeTime(double seconds) { doNoteComputeTime(seconds); }

 protected:
  /// Names default to "x[i]" / "u[i]" when empty; otherwise their sizes must be nx / nu.
  Plant(std::string name, int nx, int nu, std::vector<std::string> state_names = {},
        std::vector<std::string> input_names = {});
  virtual void doReset(double t0, const VectorCRef& x0) = 0;
  virtual void doStep(double t, double dt, VectorRef x, const VectorCRef& u) = 0;
  /// Default: applied = u.
  virtual void doAppliedInput(double t, const VectorCRef& u, VectorRef applied) const;
  /// Default: measured = x.
  virtual void doMeasure(double t, const VectorCRef& x, VectorRef measured);
  virtual void doNoteComputeTime(double /*seconds*/) {}

 private:
  std::string name_;
  int nx_;
  int nu_;
  std::vector<std::string> state_names_;
  std::vector<std::string> input_names_;
};

}  // namespace octane::experiments
