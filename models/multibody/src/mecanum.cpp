#include "octane/models/multibody/mecanum.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <string>
#include <utility>

#include "octane/core/error.hpp"

namespace octane::models::multibody {

MecanumDrive::MecanumDrive(std::vector<MecanumWheel> wheels, double radius, double spin_inertia)
    : wheels_(std::move(wheels)), radius_(radius), spin_inertia_(spin_inertia) {
  requirePositive("mecanum drive wheel radius", radius);
  requirePositive("mecanum drive wheel spin inertia", spin_inertia);
  if (wheels_.size() < 3) {
    throw Error("mecanum drive: at least 3 wheels are needed for a planar twist, got " +
                std::to_string(wheels_.size()));
  }
  W_.resize(static_cast<Eigen::Index>(wheels_.size()), 3);
  for (std::size_t j = 0; j < wheels_.size(); ++j) {
    const MecanumWheel& w = wheels_[j];
    requireFinite("mecanum drive wheel " + std::to_string(j + 1) + " position", w.position);
    if (!std::isfinite(w.roller_angle) || std::cos(w.roller_angle) < 1e-6) {
      throw Error("mecanum drive wheel " + std::to_string(j + 1) +
                  ": roller angle must be finite and strictly within (-90, 90) deg");
    }
    const double t = std::tan(w.roller_angle);
    W_.row(static_cast<Eigen::Index>(j)) << 1.0, t, t * w.position.x() - w.position.y();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(W_);
  if (svd.singularValues()(2) < 1e-9 * svd.singularValues()(0)) {
    throw Error("mecanum drive: wheel layout cannot produce every planar twist (W has rank < 3)");
  }
  const Eigen::Matrix3d WtW = W_.transpose() * W_;
  K_ = (spin_inertia_ / (radius_ * radius_)) * WtW;
  torque_map_ = radius_ * W_ * WtW.inverse();
}

void MecanumDrive::wheelRates(const Eigen::Vector3d& body_twist,
                              Eigen::Ref<Eigen::VectorXd> rates) const {
  requireSize("mecanum drive wheel rates output", rates.size(), wheelCount());
  rates.noalias() = W_ * body_twist;
  rates /= radius_;
}

Eigen::Vector3d MecanumDrive::bodyTwist(const Eigen::Ref<const Eigen::VectorXd>& rates) const {
  requireSize("mecanum drive wheel rates", rates.size(), wheelCount());
  return radius_ * (W_.transpose() * W_).ldlt().solve(W_.transpose() * rates);
}

void MecanumDrive::wheelTorques(const Eigen::Vector3d& wrench,
                                Eigen::Ref<Eigen::VectorXd> torques) const {
  requireSize("mecanum drive wheel torques output", torques.size(), wheelCount());
  torques.noalias() = torque_map_ * wrench;
}

}  // namespace octane::models::multibody
