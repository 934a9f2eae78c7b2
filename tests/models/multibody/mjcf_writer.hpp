#pragma once
// Writes the MJCF twin of octane kinematic trees, so MuJoCo can serve as an independent engine:
// each body becomes an MJCF body at its placement with its one joint at the body origin, and its
// inertia as an explicit <inertial>; each frame becomes a site. Bodies without mass carry their
// joint into the next body down the chain (MuJoCo composes several joints of one body in order),
// which is exact when the child's placement is the identity, as in a planar base.

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

#include "octane/models/multibody/kinematic_tree.hpp"

namespace octane::testing {

namespace mb = octane::models::multibody;

/// MJCF names of octane bodies, joints and frames: spaces become underscores.
inline std::string mjName(std::string s) {
  for (char& c : s) {
    if (c == ' ') c = '_';
  }
  return s;
}

inline std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

inline std::string vec3(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

inline std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

inline std::string inertial(const mb::Inertia<double>& in) {
  const Eigen::Vector3d c = in.h / in.m;
  const Eigen::Matrix3d cx = mb::skew<double>(c);
  const Eigen::Matrix3d Ic = in.Ibar + in.m * cx * cx;
  return "<inertial pos=\"" + vec3(c) + "\" mass=\"" + num(in.m) + "\" fullinertia=\"" +
         num(Ic(0, 0)) + " " + num(Ic(1, 1)) + " " + num(Ic(2, 2)) + " " + num(Ic(0, 1)) + " " +
         num(Ic(0, 2)) + " " + num(Ic(1, 2)) + "\"/>\n";
}

inline std::string jointXml(const mb::Body& b) {
  return "<joint name=\"" + mjName(b.name) + "\" type=\"" +
         (b.joint == mb::JointType::kRevolute ? "hinge" : "slide") + "\" axis=\"" + vec3(b.axis) +
         "\" pos=\"0 0 0\" limited=\"false\"/>\n";
}

inline std::string placementAttrs(const mb::Transform<double>& X) {
  return " pos=\"" + vec3(X.p) + "\" quat=\"" + quat(X.R) + "\"";
}

// `placement` is the pose of the MJCF body in its MJCF parent; `pending_joints` the joints of
// massless ancestors merged into this body.
inline void writeBody(const mb::KinematicTree& tree, int i, std::ostringstream& os,
                      const std::string& placement, std::string pending_joints) {
  const auto& bodies = tree.bodies();
  const mb::Body& b = bodies[static_cast<std::size_t>(i)];
  std::vector<int> children;
  for (int k = 0; k < tree.nq(); ++k) {
    if (bodies[static_cast<std::size_t>(k)].parent == i) children.push_back(k);
  }
  pending_joints += jointXml(b);
  if (b.inertia.m == 0.0 && children.size() == 1) {
    const mb::Body& c = bodies[static_cast<std::size_t>(children[0])];
    if (c.placement.p.norm() == 0.0 && c.placement.R.isIdentity(0.0)) {
      writeBody(tree, children[0], os, placement, pending_joints);
      return;
    }
  }
  os << "<body name=\"" << mjName(b.name) << "\"" << placement << ">\n" << pending_joints;
  if (b.inertia.m > 0.0) os << inertial(b.inertia);
  for (const auto& fr : tree.frames()) {
    if (fr.body == i) {
      os << "<site name=\"" << mjName(fr.name) << "\"" << placementAttrs(fr.placement) << "/>\n";
    }
  }
  for (int k : children) {
    writeBody(tree, k, os, placementAttrs(bodies[static_cast<std::size_t>(k)].placement), "");
  }
  os << "</body>\n";
}

/// The <body> elements of a tree (to go inside <worldbody>).
inline std::string treeBodies(const mb::KinematicTree& tree) {
  std::ostringstream os;
  for (int k = 0; k < tree.nq(); ++k) {
    const mb::Body& b = tree.bodies()[static_cast<std::size_t>(k)];
    if (b.parent < 0) writeBody(tree, k, os, placementAttrs(b.placement), "");
  }
  return os.str();
}

/// Loads an MJCF string through a temporary file; throws std::runtime_error with MuJoCo's message.
inline mjModel* loadMjcf(const std::string& xml, const std::string& tag) {
  const std::string path = "/tmp/octane_mjcf_" + tag + "_" + std::to_string(::getpid()) + ".xml";
  {
    std::ofstream f(path);
    f << xml;
  }
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  std::remove(path.c_str());
  if (!m) throw std::runtime_error(std::string("MuJoCo could not load the MJCF: ") + err);
  return m;
}

}  // namespace octane::testing
