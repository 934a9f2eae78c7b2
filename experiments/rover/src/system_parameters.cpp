#include <cmath>
#include <numbers>
#include <string>

#include "octane/core/error.hpp"
#include "octane/experiments/rover/paper_constants.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void requireRotation(const std::string& what, const Eigen::Matrix3d& R) {
  requireFinite(what, R);
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 || R.determinant() < 0.0) {
    throw Error(what + ": not a rotation matrix (orthonormal, determinant +1)");
  }
}

}  // namespace

mb::Transform<double> paperGrasp(Arm arm) {
  // G_L at (0, -0.5, 0) in the load frame. docs/system.md's printed rotation [x: +z_load, y: -x_load,
  // z: +y_load] has determinant -1 (not a rotation), and no right-handed reading of it has a
  // grasp-IK solution near the seed theta0. The seed reaches the grasp point exactly, and every
  // nominal number docs/system.md prints (smallest singular value 0.45, condition 6.3, holding
  // torques) is that of the seed; so the grasp orientation is the seed's end-effector orientation,
  // given here as a rotation vector (docs/multibody.md, decisions).
  const Eigen::Vector3d grasp_rotation_vector(-0.261916, 0.013176, 1.400693);
  mb::Transform<double> left;
  left.R = Eigen::AngleAxisd(grasp_rotation_vector.norm(), grasp_rotation_vector.normalized())
               .toRotationMatrix();
  left.p = Eigen::Vector3d(0.0, -0.5, 0.0);
  if (arm == Arm::Left) return left;
  mb::Transform<double> half_turn;
  half_turn.R = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return half_turn * left;
}

RoverSystemParameters::RoverSystemParameters() {
  dh = {mb::DhRow{0.1, 0.0, 90.0 * kDeg}, mb::DhRow{0.1, 0.0, 90.0 * kDeg},
        mb::DhRow{0.0, 1.0, 0.0},         mb::DhRow{0.0, 1.0, 0.0},
        mb::DhRow{0.1, 0.0, 90.0 * kDeg}, mb::DhRow{0.1, 0.0, 90.0 * kDeg},
        mb::DhRow{1.0, 0.0, 0.0}};
  links = {mb::LinkBox{1.0, 0.1, 0.1, 0.1}, mb::LinkBox{1.0, 0.1, 0.1, 0.1},
           mb::LinkBox{3.0, 1.0, 0.1, 0.1}, mb::LinkBox{5.0, 1.0, 0.1, 0.1},
           mb::LinkBox{3.0, 0.1, 0.1, 0.1}, mb::LinkBox{1.0, 0.1, 0.1, 0.1},
           mb::LinkBox{3.0, 1.0, 0.1, 0.1}};
  grasp_L = paperGrasp(Arm::Left);
  grasp_R = paperGrasp(Arm::Right);
}

std::vector<std::pair<std::string, double*>> RoverSystemParameters::fields() {
  std::vector<std::pair<std::string, double*>> f = {
      {"gravity", &gravity},
      {"rover.mass", &rover_mass},
      {"rover.box_x", &rover_box.x()},
      {"rover.box_y", &rover_box.y()},
      {"rover.box_z", &rover_box.z()},
      {"rover.com_height", &rover_com_height},
      {"arm.base_height", &arm_base_height},
      {"wheel.radius", &wheel_radius},
      {"wheel.a", &wheel_a},
      {"wheel.b", &wheel_b},
      {"wheel.roller_angle_deg", &roller_angle_deg},
      {"wheel.spin_inertia", &wheel_spin_inertia},
      {"load.mass", &load_mass},
      {"load.box_x", &load_box.x()},
      {"load.box_y", &load_box.y()},
      {"load.box_z", &load_box.z()},
      {"load.x", &load_position.x()},
      {"load.y", &load_position.y()},
      {"load.z", &load_position.z()},
      {"rover_L.x", &rover_L_pose.x()},
      {"rover_L.y", &rover_L_pose.y()},
      {"rover_L.psi_deg", &rover_L_pose.z()},
      {"rover_R.x", &rover_R_pose.x()},
      {"rover_R.y", &rover_R_pose.y()},
      {"rover_R.psi_deg", &rover_R_pose.z()},
      {"limits.wheel_torque", &wheel_torque_limit},
      {"stabilisation.frequency", &stabilisation_frequency},
  };
  for (std::size_t k = 0; k < 7; ++k) {
    const std::string j = std::to_string(k + 1);
    f.emplace_back("arm.link" + j + ".mass", &links[k].mass);
    f.emplace_back("arm.link" + j + ".length", &links[k].length);
    f.emplace_back("arm.link" + j + ".width", &links[k].width);
    f.emplace_back("arm.link" + j + ".height", &links[k].height);
    f.emplace_back("arm.theta0_deg" + j, &theta0_deg[k]);
    f.emplace_back("limits.joint" + j + "_torque", &joint_torque_limit[k]);
  }
  return f;
}

std::vector<std::string> RoverSystemParameters::keys() const {
  std::vector<std::string> k;
  for (auto& [name, ptr] : const_cast<RoverSystemParameters*>(this)->fields()) k.push_back(name);
  return k;
}

void RoverSystemParameters::set(std::string_view key, double value) {
  auto f = fields();
  for (auto& [name, ptr] : f) {
    if (name == key) {
      if (!std::isfinite(value)) {
        throw Error("rover system parameter '" + name + "': value must be finite");
      }
      *ptr = value;
      return;
    }
  }
  std::string valid;
  for (auto& [name, ptr] : f) valid += (valid.empty() ? "" : ", ") + name;
  throw Error("rover system parameters: unknown key '" + std::string(key) +
              "' (valid keys: " + valid + ")");
}

void RoverSystemParameters::validate() const {
  auto positive = [](const std::string& key, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw Error("rover system parameter '" + key + "': expected a positive finite value, got " +
                  formatNumber(v));
    }
  };
  if (!(gravity >= 0.0) || !std::isfinite(gravity)) {
    throw Error("rover system parameter 'gravity': expected a finite value >= 0, got " +
                formatNumber(gravity));
  }
  positive("rover.mass", rover_mass);
  positive("rover.box_x", rover_box.x());
  positive("rover.box_y", rover_box.y());
  positive("rover.box_z", rover_box.z());
  positive("rover.com_height", rover_com_height);
  positive("arm.base_height", arm_base_height);
  positive("wheel.radius", wheel_radius);
  positive("wheel.a", wheel_a);
  positive("wheel.b", wheel_b);
  positive("wheel.spin_inertia", wheel_spin_inertia);
  if (!(std::abs(roller_angle_deg) < 89.0)) {
    throw Error("rover system parameter 'wheel.roller_angle_deg': expected |angle| < 89 deg, got " +
                formatNumber(roller_angle_deg));
  }
  positive("load.mass", load_mass);
  positive("load.box_x", load_box.x());
  positive("load.box_y", load_box.y());
  positive("load.box_z", load_box.z());
  requireFinite("rover system parameter 'load position'", load_position);
  requireFinite("rover system parameter 'rover_L pose'", rover_L_pose);
  requireFinite("rover system parameter 'rover_R pose'", rover_R_pose);
  for (std::size_t k = 0; k < 7; ++k) {
    const std::string j = std::to_string(k + 1);
    positive("arm.link" + j + ".mass", links[k].mass);
    positive("arm.link" + j + ".length", links[k].length);
    positive("arm.link" + j + ".width", links[k].width);
    positive("arm.link" + j + ".height", links[k].height);
    positive("limits.joint" + j + "_torque", joint_torque_limit[k]);
    if (!std::isfinite(theta0_deg[k]) || !std::isfinite(dh[k].d) || !std::isfinite(dh[k].a) ||
        !std::isfinite(dh[k].alpha)) {
      throw Error("rover system parameters: arm row " + j + " has a non-finite entry");
    }
  }
  positive("limits.wheel_torque", wheel_torque_limit);
  if (!(stabilisation_frequency >= 0.0) || !std::isfinite(stabilisation_frequency)) {
    throw Error("rover system parameter 'stabilisation.frequency': expected a finite value >= 0");
  }
  requireRotation("rover system parameter 'grasp_L' rotation", grasp_L.R);
  requireRotation("rover system parameter 'grasp_R' rotation", grasp_R.R);
  requireFinite("rover system parameter 'grasp_L' position", grasp_L.p);
  requireFinite("rover system parameter 'grasp_R' position", grasp_R.p);
}

}  // namespace octane::experiments
