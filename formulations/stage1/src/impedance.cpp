#include "octane/formulations/stage1/impedance.hpp"

#include "octane/core/error.hpp"

namespace octane::formulations {

void ImpedanceSettings::validate() const {
  const auto check = [](const char* name, const Matrix6& A) {
    const std::string what = std::string("ImpedanceSettings.") + name;
    requireFinite(what, A);
    if ((A - A.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + A.cwiseAbs().maxCoeff())) {
      throw Error(what + ": expected a symmetric matrix");
    }
    Eigen::LLT<Matrix6> llt(A);
    if (llt.info() != Eigen::Success) throw Error(what + ": expected a positive definite matrix");
  };
  check("M", M);
  check("B", B);
  check("K", K);
}

ImpedanceLaw::ImpedanceLaw(ImpedanceSettings settings) : settings_(std::move(settings)) {
  settings_.validate();
  M_llt_.compute(settings_.M);
}

void ImpedanceLaw::poseError(const Transform<double>& desired, const Transform<double>& actual,
                             Vector6& error) {
  error.head<3>() = models::multibody::rotationLog<double>(desired.R * actual.R.transpose());
  error.tail<3>() = desired.p - actual.p;
}

void ImpedanceLaw::commandedAcceleration(const RigidMotion& desired,
                                         const Transform<double>& actual,
                                         const Vector6& actual_velocity, Vector6& a_cmd) const {
  Vector6 e;
  poseError(desired.pose, actual, e);
  a_cmd.noalias() = settings_.K * e;
  a_cmd.noalias() += settings_.B * (desired.velocity - actual_velocity);
  M_llt_.solveInPlace(a_cmd);
  if (settings_.feedforward) a_cmd += desired.acceleration;
}

}  // namespace octane::formulations
