#pragma once
/// @file
/// Kinematic trees of rigid bodies with one-degree-of-freedom joints, and the rigid-body
/// algorithms on them (forward kinematics, frame Jacobians and Jdot*qdot, recursive Newton-Euler
/// inverse dynamics, composite-rigid-body mass matrix).
///
/// As in Pinocchio, a KinematicTree is an immutable model and TreeData<S> the workspace of one
/// evaluation, created once with every size fixed; the algorithms are free functions that write
/// into it and never allocate. Every algorithm is generic over the scalar S and explicitly
/// instantiated in the library for double and for octane::AutoDiffScalarN<kTreeAutoDiffChunk>
/// (core/autodiff.hpp: forward mode, 20 directions); a model that needs another scalar
/// instantiates them for it with tree_algorithms_impl.hpp.
///
/// Body i moves with joint i (nq = nv = number of bodies): its frame is
/// pose(parent) * placement_i * joint_i(q_i), where a revolute joint rotates by q_i about its axis
/// and a prismatic joint translates by q_i along it (axis given in the body's own frame).
/// Massless bodies (zero inertia) compose multi-DOF joints such as a planar base.

#include <string>
#include <vector>

#include "octane/core/types.hpp"
#include "octane/models/multibody/spatial.hpp"

namespace octane::models::multibody {

/// Directions of the autodiff scalar the library instantiates the algorithms for: derivatives
/// with respect to more inputs are taken in chunks of this many (models/urdf does).
inline constexpr int kTreeAutoDiffChunk = 20;

enum class JointType { kRevolute, kPrismatic };

/// One body and the joint that connects it to its parent.
struct Body {
  std::string name;
  int parent = -1;              ///< index of the parent body, -1 for the world
  Transform<double> placement;  ///< joint frame in the parent body's frame at q = 0
  JointType joint = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit joint axis in the body frame
  Inertia<double> inertia;                          ///< in the body frame
  int axis_index = -1;    ///< 0, 1, 2 when axis is exactly X, Y or Z (set by addBody), else -1
  bool massless = false;  ///< zero inertia (set by addBody / addInertia)
};

/// A frame fixed on a body (an end-effector, a grasp, a sensor).
struct Frame {
  std::string name;
  int body = -1;
  Transform<double> placement;  ///< pose of the frame in the body frame
};

class KinematicTree {
 public:
  /// Gravity as an acceleration in world coordinates (default: 9.81 m/s^2 along -Z).
  explicit KinematicTree(const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));

  /// Adds a body; parent must already exist (-1: the world). Returns its index (= its joint's
  /// index in q). Throws octane::Error for a bad parent, a non-unit axis or a non-physical
  /// inertia (negative mass, inertia not positive semi-definite).
  int addBody(const Body& body);
  /// Adds a frame on an existing body; returns its index.
  int addFrame(const Frame& frame);
  /// Adds inertia (given in the body frame) to an existing body, e.g. a link box.
  void addInertia(int body, const Inertia<double>& inertia);

  int nq() const noexcept { return static_cast<int>(bodies_.size()); }
  int nv() const noexcept { return nq(); }
  const std::vector<Body>& bodies() const noexcept { return bodies_; }
  const std::vector<Frame>& frames() const noexcept { return frames_; }
  const Eigen::Vector3d& gravity() const noexcept { return gravity_; }
  /// Index of the body or frame with this name; throws octane::Error if there is none.
  int bodyIndex(const std::string& name) const;
  int frameIndex(const std::string& name) const;

 private:
  void checkInertia(const std::string& what, const Inertia<double>& inertia) const;

  Eigen::Vector3d gravity_;
  std::vector<Body> bodies_;
  std::vector<Frame> frames_;
};

/// Workspace of the tree algorithms for scalar S. Made once from a tree; never reallocates.
template <typename S>
struct TreeData {
  explicit TreeData(const KinematicTree& tree);

  std::vector<Transform<S>> liMi;  ///< body i in its parent
  std::vector<Transform<S>> oMi;   ///< body i in the world
  std::vector<Vec6<S>> v;          ///< body twists (body frame; forwardKinematics only)
  std::vector<Vec6<S>> a_bias;     ///< accelerations at qddot = 0, no gravity (body frame; ditto)
  std::vector<Vec6<S>> a;          ///< RNEA accelerations (body frame, gravity included)
  std::vector<Vec6<S>> f;          ///< RNEA body forces (body frame)
  std::vector<Inertia<S>> Ic;      ///< composite inertias (world frame, after crba)
  std::vector<Transform<S>> placement;  ///< the tree's placements and inertias in scalar S,
  std::vector<Inertia<S>> inertia;      ///< converted once (poses and RNEA use the double ones)
  std::vector<Vec6<S>> S_world;         ///< joint axes as spatial motions at the world origin
  std::vector<Vec6<S>> v_world;         ///< body twists at the world origin
  std::vector<Vec6<S>> a_bias_world;    ///< a_bias at the world origin
  MatX<S> M;                            ///< joint-space mass matrix (crba)
  VecX<S> tau;                          ///< joint forces (rnea)
};

/// Poses of every body (oMi, liMi).
template <typename S>
void forwardKinematics(const KinematicTree& tree, TreeData<S>& data,
                       const Eigen::Ref<const VecX<S>>& q);
/// Poses, twists and the velocity-product accelerations (used by frameJdotQdot).
template <typename S>
void forwardKinematics(const KinematicTree& tree, TreeData<S>& data,
                       const Eigen::Ref<const VecX<S>>& q, const Eigen::Ref<const VecX<S>>& v);

/// World pose of a frame (after forwardKinematics).
template <typename S>
Transform<S> framePose(const KinematicTree& tree, const TreeData<S>& data, int frame);
/// Jacobian J (6 x nv) of the frame's (angular; linear) velocity, world-aligned, linear part the
/// velocity of the frame's origin (after forwardKinematics with q).
template <typename S>
void frameJacobian(const KinematicTree& tree, const TreeData<S>& data, int frame,
                   Eigen::Ref<Eigen::Matrix<S, 6, Eigen::Dynamic>> J);
/// World-aligned (angular; linear) velocity of the frame (after forwardKinematics with q, v).
template <typename S>
Vec6<S> frameVelocity(const KinematicTree& tree, const TreeData<S>& data, int frame);
/// Jdot*qdot of frameJacobian: the frame's angular acceleration and the classical linear
/// acceleration of its origin at qddot = 0 (after forwardKinematics with q, v).
template <typename S>
Vec6<S> frameJdotQdot(const KinematicTree& tree, const TreeData<S>& data, int frame);

/// Inverse dynamics tau = M(q) a + c(q, v) with gravity; result in data.tau.
template <typename S>
void rnea(const KinematicTree& tree, TreeData<S>& data, const Eigen::Ref<const VecX<S>>& q,
          const Eigen::Ref<const VecX<S>>& v, const Eigen::Ref<const VecX<S>>& a);
/// Joint-space mass matrix M(q) (both triangles); result in data.M.
template <typename S>
void crba(const KinematicTree& tree, TreeData<S>& data, const Eigen::Ref<const VecX<S>>& q);
/// Everything at once, sharing one kinematics pass: what forwardKinematics(q, v) computes, the
/// bias forces c(q, v) = rnea(q, v, 0) into data.tau and the mass matrix into data.M. Runs in
/// world coordinates (Featherstone's spatial vectors at the world origin): data.f, data.Ic,
/// v_world, a_bias_world are filled, the body-frame data.v, data.a_bias are not.
template <typename S>
void computeAllTerms(const KinematicTree& tree, TreeData<S>& data,
                     const Eigen::Ref<const VecX<S>>& q, const Eigen::Ref<const VecX<S>>& v);

}  // namespace octane::models::multibody
