#include "octane/experiments/rover/load_reference.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::experiments {

using mb::eulerZyx;
using mb::eulerZyxAngularAcceleration;
using mb::eulerZyxAngularVelocity;

void LoadReferenceSettings::validate() const {
  const auto finite3 = [](const char* what, const Matrix3& m) {
    if (!m.allFinite())
      throw Error(std::string("LoadReferenceSettings.") + what + ": expected finite entries");
  };
  finite3("nominal.R", nominal.R);
  if ((nominal.R.transpose() * nominal.R - Matrix3::Identity()).norm() > 1e-9 ||
      nominal.R.determinant() < 0.0) {
    throw Error("LoadReferenceSettings.nominal.R: expected a rotation matrix");
  }
  if (!nominal.p.allFinite() || !translation.allFinite() || !euler_zyx.allFinite()) {
    throw Error("LoadReferenceSettings: nominal.p, translation and euler_zyx must be finite");
  }
  requirePositive("LoadReferenceSettings.move_duration", move_duration);
  if (!(hold_duration >= 0.0) || !std::isfinite(hold_duration)) {
    std::ostringstream os;
    os << "LoadReferenceSettings.hold_duration: expected a finite value >= 0, got "
       << hold_duration;
    throw Error(os.str());
  }
}

LoadReference::LoadReference(LoadReferenceSettings settings) : settings_(std::move(settings)) {
  settings_.validate();
}

void LoadReference::evaluate(double t, RigidMotion& out) const {
  if (!std::isfinite(t)) {
    std::ostringstream os;
    os << "LoadReference::evaluate t: expected a finite time, got " << t;
    throw Error(os.str());
  }
  const double T = settings_.move_duration;
  const double tau = std::clamp(t / T, 0.0, 1.0);
  const double moving = (t > 0.0 && t < T) ? 1.0 : 0.0;
  const double s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double ds = moving * 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / T;
  const double dds = moving * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T);

  const Vector3 angles = s * settings_.euler_zyx;
  const Vector3 rates = ds * settings_.euler_zyx;
  const Vector3 accs = dds * settings_.euler_zyx;
  // The Euler rotation acts in the world frame on top of the nominal orientation, so the
  // world-frame angular velocity is that of the Euler part alone.
  out.pose.R = eulerZyx(angles) * settings_.nominal.R;
  out.pose.p = settings_.nominal.p + s * settings_.translation;
  out.velocity.head<3>() = eulerZyxAngularVelocity(angles, rates);
  out.velocity.tail<3>() = ds * settings_.translation;
  out.acceleration.head<3>() = eulerZyxAngularAcceleration(angles, rates, accs);
  out.acceleration.tail<3>() = dds * settings_.translation;
}

}  // namespace octane::experiments
