#include "octane/models/multibody/builders.hpp"

#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::models::multibody {

Transform<double> dhFixedPart(const DhRow& row) {
  Transform<double> t;
  t.R = Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  t.p = Eigen::Vector3d(row.a, 0.0, row.d);
  return t;
}

DhChain addDhChain(KinematicTree& tree, int parent, const Transform<double>& base,
                   const std::vector<DhRow>& rows, const std::vector<LinkBox>& links,
                   const std::string& prefix) {
  if (rows.size() != links.size()) {
    throw Error("DH chain '" + prefix + "': " + std::to_string(rows.size()) + " rows but " +
                std::to_string(links.size()) + " link boxes (expected one box per row)");
  }
  if (rows.empty()) throw Error("DH chain '" + prefix + "': no rows");
  DhChain chain;
  Transform<double> placement = base;
  for (std::size_t f = 0; f < rows.size(); ++f) {
    const DhRow& row = rows[f];
    const LinkBox& box = links[f];
    const std::string name = prefix + "joint" + std::to_string(f + 1);
    if (!std::isfinite(row.d) || !std::isfinite(row.a) || !std::isfinite(row.alpha)) {
      throw Error("DH chain '" + prefix + "' row " + std::to_string(f + 1) + ": non-finite entry");
    }
    const bool has_d = row.d != 0.0;
    const bool has_a = row.a != 0.0;
    if (has_d == has_a) {
      throw Error("DH chain '" + prefix + "' row " + std::to_string(f + 1) +
                  ": exactly one of d and a must be non-zero to place the link box");
    }
    if (!(box.mass > 0.0) || !(box.length > 0.0) || !(box.width > 0.0) || !(box.height > 0.0) ||
        !std::isfinite(box.mass + box.length + box.width + box.height)) {
      throw Error("DH chain '" + prefix + "' link " + std::to_string(f + 1) +
                  ": mass and box sizes must be positive and finite");
    }
    // Box in the body frame (DH frame f-1 rotated by theta_f): a d-segment runs along z from the
    // origin; an a-segment runs along x (x_f equals this frame's x because Rot_x comes last).
    Eigen::Vector3d size;
    Eigen::Vector3d com;
    if (has_d) {
      size = Eigen::Vector3d(box.width, box.height, box.length);
      com = Eigen::Vector3d(0.0, 0.0, row.d / 2.0);
    } else {
      size = Eigen::Vector3d(box.length, box.width, box.height);
      com = Eigen::Vector3d(row.a / 2.0, 0.0, 0.0);
    }
    Body b;
    b.name = name;
    b.parent = parent;
    b.placement = placement;
    b.joint = JointType::kRevolute;
    b.axis = Eigen::Vector3d::UnitZ();
    b.inertia = Inertia<double>::fromCom(box.mass, com, boxInertia(box.mass, size));
    parent = tree.addBody(b);
    chain.bodies.push_back(parent);
    placement = dhFixedPart(row);
  }
  chain.end_frame = tree.addFrame(Frame{prefix + "end", parent, placement});
  return chain;
}

PlanarBase addPlanarBase(KinematicTree& tree, const Inertia<double>& inertia,
                         const std::string& prefix) {
  PlanarBase base;
  Body bx;
  bx.name = prefix + "x";
  bx.parent = -1;
  bx.joint = JointType::kPrismatic;
  bx.axis = Eigen::Vector3d::UnitX();
  base.x = tree.addBody(bx);
  Body by;
  by.name = prefix + "y";
  by.parent = base.x;
  by.joint = JointType::kPrismatic;
  by.axis = Eigen::Vector3d::UnitY();
  base.y = tree.addBody(by);
  Body bpsi;
  bpsi.name = prefix + "psi";
  bpsi.parent = base.y;
  bpsi.joint = JointType::kRevolute;
  bpsi.axis = Eigen::Vector3d::UnitZ();
  bpsi.inertia = inertia;
  base.yaw = tree.addBody(bpsi);
  return base;
}

}  // namespace octane::models::multibody
