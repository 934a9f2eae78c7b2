#pragma once
/// @file
/// Kinematics and spin inertia of a set of mecanum wheels on a planar base.
///
/// Body twist of the base nu = (v_x, v_y, w) in the base frame. Wheel j at (x_j, y_j) with roller
/// axis at angle beta_j to the base x axis (its rolling direction) does not slip along the roller
/// axis: s * w_j = v_x + tan(beta_j) v_y + (tan(beta_j) x_j - y_j) w, i.e. wheel rates = W nu / s.
/// With docs/system.md's wheels this is eqs 4-7 of the paper.

#include <array>
#include <vector>

#include <Eigen/Core>

namespace octane::models::multibody {

struct MecanumWheel {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< wheel centre in the base frame
  double roller_angle = 0.0;  ///< rad, roller axis (cos, sin) in the base frame; |.| < 90 deg
};

class MecanumDrive {
 public:
  /// Throws octane::Error for a non-positive radius or spin inertia, fewer than three wheels,
  /// a roller axis at 90 deg to the rolling direction, or wheels whose W has rank < 3.
  MecanumDrive(std::vector<MecanumWheel> wheels, double radius, double spin_inertia);

  int wheelCount() const noexcept { return static_cast<int>(wheels_.size()); }
  double radius() const noexcept { return radius_; }
  double spinInertia() const noexcept { return spin_inertia_; }
  /// The wheel-count x 3 map: wheel rates = W nu / s.
  const Eigen::MatrixXd& W() const noexcept { return W_; }
  /// Body-frame planar inertia the spinning wheels add: (I_w / s^2) W^T W.
  const Eigen::Matrix3d& spinInertiaMatrix() const noexcept { return K_; }

  /// Wheel rates for a body twist (output size wheelCount()).
  void wheelRates(const Eigen::Vector3d& body_twist, Eigen::Ref<Eigen::VectorXd> rates) const;
  /// Body twist from wheel rates (least squares; exact for rates W nu / s).
  Eigen::Vector3d bodyTwist(const Eigen::Ref<const Eigen::VectorXd>& rates) const;
  /// The wheel-count x 3 map s W (W^T W)^-1 from a wrench to its minimum-norm wheel torques
  /// (what wheelTorques() applies), for controllers that put wheel-torque limits on the wrench.
  const Eigen::Matrix<double, Eigen::Dynamic, 3>& torqueMap() const noexcept { return torque_map_; }
  /// Minimum-norm wheel torques with (1/s) W^T tau = wrench (F_x, F_y, M_z in the base frame).
  void wheelTorques(const Eigen::Vector3d& wrench, Eigen::Ref<Eigen::VectorXd> torques) const;

 private:
  std::vector<MecanumWheel> wheels_;
  double radius_;
  double spin_inertia_;
  Eigen::MatrixXd W_;
  Eigen::Matrix3d K_;
  Eigen::Matrix<double, Eigen::Dynamic, 3> torque_map_;  // s W (W^T W)^-1
};

}  // namespace octane::models::multibody
