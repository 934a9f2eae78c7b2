#include "octane/experiments/harness/plant_faults.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane::experiments {

const char* toString(ActuatorFault::Kind kind) noexcept {
  switch (kind) {
    case ActuatorFault::Kind::Lost:
      return "lost";
    case ActuatorFault::Kind::Stuck:
      return "stuck";
    case ActuatorFault::Kind::Limit:
      return "limit";
  }
  return "unknown";
}

bool PlantFaults::any() const noexcept {
  return !actuators.empty() || (noise_std.size() > 0 && (noise_std.array() != 0.0).any()) ||
         (bias.size() > 0 && (bias.array() != 0.0).any()) || delay == DelayMode::ComputeTime ||
         latency > 0.0;
}

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& expected, double got) {
  std::ostringstream os;
  os << "plant faults " << field << ": expected " << expected << ", got " << got;
  throw Error(os.str());
}

void checkStateVector(const char* field, const Vector& v, int nx, bool non_negative) {
  if (v.size() == 0) return;
  requireSize(std::string("plant faults ") + field, v.size(), nx);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const std::string entry = std::string(field) + "[" + std::to_string(i) + "]";
    if (!std::isfinite(v[i])) fail(entry, "a finite number", v[i]);
    if (non_negative && v[i] < 0.0) fail(entry, "a number >= 0", v[i]);
  }
}

}  // namespace

void PlantFaults::validate(int nx, int nu, const Vector& nominal_lower,
                           const Vector& nominal_upper) const {
  if (nominal_lower.size() != 0)
    requireSize("plant faults nominal lower limits", nominal_lower.size(), nu);
  if (nominal_upper.size() != 0)
    requireSize("plant faults nominal upper limits", nominal_upper.size(), nu);
  for (std::size_t f = 0; f < actuators.size(); ++f) {
    const ActuatorFault& a = actuators[f];
    const std::string field = "actuators[" + std::to_string(f) + "]";
    if (a.input < 0 || a.input >= nu) {
      fail(field + ".input", "an input index in 0.." + std::to_string(nu - 1), a.input);
    }
    if (!std::isfinite(a.time) || a.time < 0.0)
      fail(field + ".time", "a finite time >= 0 s", a.time);
    if (a.value && !std::isfinite(*a.value)) fail(field + ".value", "a finite number", *a.value);
    if (!(a.scale > 0.0) || !std::isfinite(a.scale)) {
      fail(field + ".scale", "a finite factor > 0", a.scale);
    }
    if (a.lower && std::isnan(*a.lower)) fail(field + ".lower", "a number", *a.lower);
    if (a.upper && std::isnan(*a.upper)) fail(field + ".upper", "a number", *a.upper);
    if (a.kind == ActuatorFault::Kind::Limit) {
      const bool has_nominal = nominal_lower.size() == nu && nominal_upper.size() == nu;
      if ((!a.lower || !a.upper) && (!has_nominal || !std::isfinite(nominal_lower[a.input]) ||
                                     !std::isfinite(nominal_upper[a.input]))) {
        throw Error("plant faults " + field +
                    ": a reduced limit by scale needs finite actuator "
                    "limits of input " +
                    std::to_string(a.input) + " (the model declares none; give lower and upper)");
      }
      const double lo = a.lower ? *a.lower : a.scale * nominal_lower[a.input];
      const double hi = a.upper ? *a.upper : a.scale * nominal_upper[a.input];
      if (lo > hi)
        fail(
            field + ".upper",
            "upper >= lower = " +
                [&] {
                  std::ostringstream os;
                  os << lo;
                  return os.str();
                }(),
            hi);
    }
  }
  checkStateVector("noise_std", noise_std, nx, true);
  checkStateVector("bias", bias, nx, false);
  if (!std::isfinite(latency) || latency < 0.0) fail("latency", "a finite time >= 0 s", latency);
}

FaultyPlant::FaultyPlant(Plant& inner, PlantFaults faults, Vector nominal_lower,
                         Vector nominal_upper)
    : Plant(inner.name(), inner.nx(), inner.nu(), inner.stateNames(), inner.inputNames()),
      inner_(&inner),
      faults_(std::move(faults)) {
  faults_.validate(nx(), nu(), nominal_lower, nominal_upper);
  const auto n = static_cast<Eigen::Index>(faults_.actuators.size());
  lower_ = Vector::Zero(n);
  upper_ = Vector::Zero(n);
  stuck_ = Vector::Zero(n);
  latched_.assign(static_cast<std::size_t>(n), 0);
  for (Eigen::Index f = 0; f < n; ++f) {
    const ActuatorFault& a = faults_.actuators[static_cast<std::size_t>(f)];
    if (a.kind != ActuatorFault::Kind::Limit) continue;
    lower_[f] = a.lower ? *a.lower : a.scale * nominal_lower[a.input];
    upper_[f] = a.upper ? *a.upper : a.scale * nominal_upper[a.input];
  }
  previous_ = Vector::Zero(nu());
  applied_ = Vector::Zero(nu());
}

void FaultyPlant::doReset(double t0, const VectorCRef& x0) {
  inner_->reset(t0, x0);
  std::fill(latched_.begin(), latched_.end(), 0);
  previous_.setZero();
  has_previous_ = false;
  compute_time_ = 0.0;
  rng_.seed(faults_.seed);
  normal_.reset();
}

void FaultyPlant::applyActuatorFaults(double t, VectorRef applied) const {
  for (std::size_t f = 0; f < faults_.actuators.size(); ++f) {
    const ActuatorFault& a = faults_.actuators[f];
    if (t < a.time) continue;
    const auto fi = static_cast<Eigen::Index>(f);
    double& u = applied[a.input];
    switch (a.kind) {
      case ActuatorFault::Kind::Lost:
        u = 0.0;
        break;
      case ActuatorFault::Kind::Stuck:
        if (a.value) {
          u = *a.value;
        } else if (latched_[f] != 0) {
          u = stuck_[fi];
        } else if (has_previous_) {
          u = previous_[a.input];
        }  // else: stuck from the start at the first value applied
        break;
      case ActuatorFault::Kind::Limit:
        u = std::clamp(u, lower_[fi], upper_[fi]);
        break;
    }
  }
}

void FaultyPlant::doAppliedInput(double t, const VectorCRef& u, VectorRef applied) const {
  inner_->appliedInput(t, u, applied);
  applyActuatorFaults(t, applied);
}

void FaultyPlant::doStep(double t, double dt, VectorRef x, const VectorCRef& u) {
  inner_->appliedInput(t, u, applied_);
  applyActuatorFaults(t, applied_);
  for (std::size_t f = 0; f < faults_.actuators.size(); ++f) {
    const ActuatorFault& a = faults_.actuators[f];
    if (a.kind == ActuatorFault::Kind::Stuck && t >= a.time && latched_[f] == 0) {
      stuck_[static_cast<Eigen::Index>(f)] = applied_[a.input];
      latched_[f] = 1;
    }
  }
  const double latency = faults_.delay == DelayMode::ComputeTime ? compute_time_ : faults_.latency;
  // The inner plant saturates again; its saturation is idempotent on what already passed it.
  if (latency <= 0.0) {
    inner_->step(t, dt, x, applied_);
  } else if (latency >= dt) {  // a whole-sample delay: the new input acts over the next sample
    inner_->step(t, dt, x, previous_);
  } else {
    inner_->step(t, latency, x, previous_);
    inner_->step(t + latency, dt - latency, x, applied_);
  }
  previous_ = applied_;
  has_previous_ = true;
}

void FaultyPlant::doMeasure(double, const VectorCRef& x, VectorRef measured) {
  measured = x;
  if (faults_.bias.size() > 0) measured += faults_.bias;
  if (faults_.noise_std.size() > 0) {
    for (Eigen::Index i = 0; i < measured.size(); ++i) {
      if (faults_.noise_std[i] > 0.0) measured[i] += faults_.noise_std[i] * normal_(rng_);
    }
  }
}

}  // namespace octane::experiments
