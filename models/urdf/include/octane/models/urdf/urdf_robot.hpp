#pragma once
/// @file
/// Loading a robot description (URDF) into a KinematicTree: a fixed-base tree of rigid links with
/// revolute, continuous and prismatic joints about or along any axis, fixed joints merged into
/// their parent link, and the joints' limits and damping.
///
/// The file is parsed by urdfdom (liburdfdom); this adapter checks it against what octane's tree
/// algorithms support and reports everything else by the name of its element: floating and planar
/// joints, mimic joints, joint friction, transmissions (unless told to ignore them), links without
/// a positive mass and positive-definite inertia. Visual and collision geometry carry no dynamics
/// and are not read.

#include <filesystem>
#include <string>
#include <vector>

#include "octane/core/types.hpp"
#include "octane/models/multibody/kinematic_tree.hpp"

namespace octane::models::urdf {

/// How a URDF becomes a tree.
struct UrdfOptions {
  /// The joints that move (any order). Empty: every revolute, continuous and prismatic joint.
  /// q follows the file's depth-first order from the root link, siblings in the order the file
  /// lists their joints. A moving joint of the file left out of a non-empty list is locked at
  /// q = 0 (it acts as a fixed joint).
  std::vector<std::string> joints;
  /// Gravity as an acceleration in world (root link) coordinates.
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  /// When true, <transmission> elements are skipped and each joint is driven directly by its
  /// input; when false (default) a file with transmissions is refused, so that a reduction or an
  /// actuator model in it is never dropped silently.
  bool ignore_transmissions = false;

  /// Throws octane::Error for non-finite gravity, empty or repeated joint names.
  void validate() const;
};

/// One moving joint of a loaded robot.
struct UrdfJoint {
  std::string name;
  bool prismatic = false;  ///< along its axis (m, N) rather than about it (rad, N m)
  double lower = 0.0;      ///< position limits; -inf/+inf for a continuous joint
  double upper = 0.0;
  double velocity = 0.0;  ///< |qdot| limit; +inf when the file gives none (absent or 0)
  double effort = 0.0;    ///< |u| limit; +inf when the file gives none (absent or 0)
  double damping = 0.0;   ///< viscous: the joint force -damping * qdot
};

/// A robot as octane's tree: body i moves with joints[i]; every link that moves is a frame of the
/// tree (named as its link), placed on the body that carries it.
struct UrdfRobot {
  std::string name;    ///< <robot name="...">
  std::string source;  ///< the file it came from (for messages)
  multibody::KinematicTree tree;
  std::vector<UrdfJoint> joints;
};

/// Reads and checks a URDF file. Throws octane::Error naming the file and the element for a
/// missing or unreadable file, malformed XML or URDF, an unsupported element, a link whose
/// <inertial> has a non-positive mass or an inertia that is not positive definite, a joint with a
/// zero axis, a joint that moves no mass, or a joint in options.joints that the file lacks.
UrdfRobot loadUrdf(const std::filesystem::path& file, const UrdfOptions& options = {});

/// The same from the XML text; `source` names it in messages.
UrdfRobot parseUrdf(const std::string& xml, const std::string& source,
                    const UrdfOptions& options = {});

/// Where a robot file named in an experiment is found: the path itself when it exists (absolute,
/// or relative to the working directory), else the robot files shipped with octane (installed
/// under <prefix>/share/octane/robots, and in the source tree). Throws octane::Error listing the
/// places looked in when none has it.
std::filesystem::path findRobotFile(const std::filesystem::path& file);

}  // namespace octane::models::urdf
