#include "octane/models/multibody/kinematic_tree.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::models::multibody {

KinematicTree::KinematicTree(const Eigen::Vector3d& gravity) : gravity_(gravity) {
  requireFinite("kinematic tree gravity", gravity);
}

void KinematicTree::checkInertia(const std::string& what, const Inertia<double>& in) const {
  if (!std::isfinite(in.m) || in.m < 0.0) {
    throw Error(what + ": mass must be finite and >= 0, got " + std::to_string(in.m));
  }
  requireFinite(what + " first moment", in.h);
  requireFinite(what + " rotational inertia", in.Ibar);
  if ((in.Ibar - in.Ibar.transpose()).norm() > 1e-12 * (1.0 + in.Ibar.norm())) {
    throw Error(what + ": rotational inertia must be symmetric");
  }
  // The 6x6 spatial inertia must be positive semi-definite for a physical body.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(in.matrix());
  if (es.eigenvalues().minCoeff() < -1e-9 * (1.0 + in.m + in.Ibar.norm())) {
    throw Error(what + ": spatial inertia is not positive semi-definite (not a physical body)");
  }
  if (in.m > 0.0) {
    // A real mass distribution has principal moments obeying the triangle inequality.
    const Eigen::Vector3d c = in.h / in.m;
    const Eigen::Matrix3d cx = skew<double>(c);
    const Eigen::Matrix3d I_com = in.Ibar + in.m * cx * cx;
    const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I_com).eigenvalues();
    const double tol = 1e-9 * (1.0 + l.cwiseAbs().maxCoeff());
    if (l(0) < -tol || l(0) + l(1) < l(2) - tol) {
      throw Error(what +
                  ": principal moments of inertia violate the triangle inequality "
                  "(no real body has them)");
    }
  }
}

int KinematicTree::addBody(const Body& body) {
  const std::string what = "kinematic tree body '" + body.name + "'";
  if (body.parent < -1 || body.parent >= nq()) {
    throw Error(what + ": parent must be -1 (world) or an existing body index in [0, " +
                std::to_string(nq()) + "), got " + std::to_string(body.parent));
  }
  requireFinite(what + " axis", body.axis);
  if (std::abs(body.axis.norm() - 1.0) > 1e-12) {
    throw Error(what + ": joint axis must be a unit vector");
  }
  requireFinite(what + " placement rotation", body.placement.R);
  requireFinite(what + " placement translation", body.placement.p);
  if ((body.placement.R.transpose() * body.placement.R - Eigen::Matrix3d::Identity()).norm() >
          1e-9 ||
      body.placement.R.determinant() < 0.0) {
    throw Error(what + ": placement rotation is not a rotation matrix");
  }
  checkInertia(what + " inertia", body.inertia);
  bodies_.push_back(body);
  Body& added = bodies_.back();
  added.axis_index = -1;
  for (int k = 0; k < 3; ++k) {
    if (added.axis == Eigen::Vector3d::Unit(k)) added.axis_index = k;
  }
  added.massless =
      added.inertia.m == 0.0 && added.inertia.h.isZero(0.0) && added.inertia.Ibar.isZero(0.0);
  return nq() - 1;
}

int KinematicTree::addFrame(const Frame& frame) {
  const std::string what = "kinematic tree frame '" + frame.name + "'";
  if (frame.body < 0 || frame.body >= nq()) {
    throw Error(what + ": body must be an existing body index in [0, " + std::to_string(nq()) +
                "), got " + std::to_string(frame.body));
  }
  requireFinite(what + " placement rotation", frame.placement.R);
  requireFinite(what + " placement translation", frame.placement.p);
  frames_.push_back(frame);
  return static_cast<int>(frames_.size()) - 1;
}

void KinematicTree::addInertia(int body, const Inertia<double>& inertia) {
  if (body < 0 || body >= nq()) {
    throw Error("kinematic tree addInertia: body index " + std::to_string(body) +
                " out of range [0, " + std::to_string(nq()) + ")");
  }
  checkInertia(
      "kinematic tree body '" + bodies_[static_cast<std::size_t>(body)].name + "' added inertia",
      inertia);
  Body& b = bodies_[static_cast<std::size_t>(body)];
  b.inertia += inertia;
  b.massless = b.inertia.m == 0.0 && b.inertia.h.isZero(0.0) && b.inertia.Ibar.isZero(0.0);
}

int KinematicTree::bodyIndex(const std::string& name) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].name == name) return static_cast<int>(i);
  }
  throw Error("kinematic tree: no body named '" + name + "'");
}

int KinematicTree::frameIndex(const std::string& name) const {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].name == name) return static_cast<int>(i);
  }
  throw Error("kinematic tree: no frame named '" + name + "'");
}

}  // namespace octane::models::multibody
