#pragma once
/// @file
/// Builders that add common sub-structures to a KinematicTree: a Denavit-Hartenberg chain with
/// link boxes, and a planar (x, y, yaw) base.

#include <string>
#include <vector>

#include "octane/models/multibody/kinematic_tree.hpp"

namespace octane::models::multibody {

/// One row of a standard DH table, A = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha); theta is
/// the joint variable.
struct DhRow {
  double d = 0.0;
  double a = 0.0;
  double alpha = 0.0;  ///< rad
};

/// A uniform box link. Its long axis lies on the segment the row adds (d z_{f-1} when d != 0,
/// a x_f when a != 0), its centre at the segment's midpoint; length is the box's extent along the
/// segment, width and height its extents across it.
struct LinkBox {
  double mass = 0.0;
  double length = 0.0;
  double width = 0.0;
  double height = 0.0;
};

/// What addDhChain added: body index of each joint (= its index in q) and the end frame.
struct DhChain {
  std::vector<int> bodies;
  int end_frame = -1;  ///< DH frame n (the end-effector frame)
};

/// Adds a revolute DH chain. Body f (joint f) has the frame of DH frame f-1 rotated by theta_f;
/// frame 0 is `base` in body `parent` (-1: the world). Adds the frame "<prefix>end" at DH frame n.
/// Throws octane::Error if rows and links differ in number, a row has both or neither of d and a
/// non-zero (its link box would have no defined segment), or a box is not physical.
DhChain addDhChain(KinematicTree& tree, int parent, const Transform<double>& base,
                   const std::vector<DhRow>& rows, const std::vector<LinkBox>& links,
                   const std::string& prefix);

/// Homogeneous transform Trans_z(d) Trans_x(a) Rot_x(alpha) of a DH row (the part after Rot_z).
Transform<double> dhFixedPart(const DhRow& row);

/// What addPlanarBase added: the x, y, yaw bodies (joint indices in q); `yaw` is the moving base.
struct PlanarBase {
  int x = -1;
  int y = -1;
  int yaw = -1;
};

/// Adds a planar base moving on the world's X-Y plane: prismatic X, prismatic Y (both massless),
/// then a revolute joint about Z carrying `inertia` (in the base frame, whose origin is on the
/// ground below the base's centre).
PlanarBase addPlanarBase(KinematicTree& tree, const Inertia<double>& inertia,
                         const std::string& prefix);

}  // namespace octane::models::multibody
