#pragma once
// Definitions of the tree algorithms, included by one .cpp per scalar type: separate translation
// units keep GCC's inliner within its growth limits (the autodiff instantiations are large), so
// the double path's small fixed-size operations stay inlined.

#include "octane/models/multibody/kinematic_tree.hpp"

namespace octane::models::multibody {
namespace {

template <typename S>
Vec6<S> motionSubspace(const Body& b) {
  Vec6<S> s = Vec6<S>::Zero();
  if (b.joint == JointType::kRevolute) {
    s.template head<3>() = b.axis.cast<S>();
  } else {
    s.template tail<3>() = b.axis.cast<S>();
  }
  return s;
}

// Pose of body i in its parent: placement * joint(q). Joints about or along a coordinate axis
// (every joint of a DH chain or planar base) take a short path.
template <typename S>
void placedJoint(const Body& b, const Transform<S>& P, const S& q, Transform<S>& out) {
  using std::cos;
  using std::sin;
  if (b.joint == JointType::kPrismatic) {
    out.R = P.R;
    if (b.axis_index >= 0) {
      out.p = P.p + P.R.col(b.axis_index) * q;
    } else {
      out.p = P.p + P.R * (b.axis.cast<S>() * q);
    }
    return;
  }
  out.p = P.p;
  if (b.axis_index >= 0) {
    // Rotation about axis k mixes the other two columns of P.R.
    const int k = b.axis_index;
    const int i = (k + 1) % 3;
    const int j = (k + 2) % 3;
    const S c = cos(q);
    const S s = sin(q);
    out.R.col(k) = P.R.col(k);
    out.R.col(i) = c * P.R.col(i) + s * P.R.col(j);
    out.R.col(j) = c * P.R.col(j) - s * P.R.col(i);
  } else {
    out.R.noalias() = P.R * axisRotation<S>(b.axis, q);
  }
}

template <typename S>
void computePoses(const KinematicTree& tree, TreeData<S>& d, const Eigen::Ref<const VecX<S>>& q) {
  const auto& bodies = tree.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    placedJoint<S>(b, d.placement[i], q(static_cast<Eigen::Index>(i)), d.liMi[i]);
    if (b.parent < 0) {
      d.oMi[i] = d.liMi[i];
    } else {
      d.oMi[i] = d.oMi[static_cast<std::size_t>(b.parent)] * d.liMi[i];
    }
  }
}

// S^T f for the joint's unit axis.
template <typename S>
S projectOnJoint(const Body& b, const Vec6<S>& f) {
  const int off = b.joint == JointType::kRevolute ? 0 : 3;
  if (b.axis_index >= 0) return f(off + b.axis_index);
  return b.axis(0) * f(off) + b.axis(1) * f(off + 1) + b.axis(2) * f(off + 2);
}

}  // namespace

template <typename S>
TreeData<S>::TreeData(const KinematicTree& tree)
    : liMi(static_cast<std::size_t>(tree.nq())),
      oMi(static_cast<std::size_t>(tree.nq())),
      v(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      a_bias(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      a(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      f(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      Ic(static_cast<std::size_t>(tree.nq())),
      placement(static_cast<std::size_t>(tree.nq())),
      inertia(static_cast<std::size_t>(tree.nq())),
      S_world(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      v_world(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      a_bias_world(static_cast<std::size_t>(tree.nq()), Vec6<S>::Zero()),
      M(MatX<S>::Zero(tree.nv(), tree.nv())),
      tau(VecX<S>::Zero(tree.nv())) {
  for (std::size_t i = 0; i < tree.bodies().size(); ++i) {
    placement[i] = tree.bodies()[i].placement.template cast<S>();
    inertia[i] = tree.bodies()[i].inertia.template cast<S>();
  }
}

template <typename S>
void forwardKinematics(const KinematicTree& tree, TreeData<S>& d,
                       const Eigen::Ref<const VecX<S>>& q) {
  computePoses(tree, d, q);
}

template <typename S>
void forwardKinematics(const KinematicTree& tree, TreeData<S>& d,
                       const Eigen::Ref<const VecX<S>>& q, const Eigen::Ref<const VecX<S>>& v) {
  computePoses(tree, d, q);
  const auto& bodies = tree.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const Vec6<S> s = motionSubspace<S>(b);
    const Vec6<S> vj = s * v(static_cast<Eigen::Index>(i));
    if (b.parent < 0) {
      d.v[i] = vj;
      d.a_bias[i].setZero();
    } else {
      const auto p = static_cast<std::size_t>(b.parent);
      d.v[i] = motionToChild(d.liMi[i], d.v[p]) + vj;
      d.a_bias[i] = motionToChild(d.liMi[i], d.a_bias[p]) + crossMotion(d.v[i], vj);
    }
    d.v_world[i] = motionToParent(d.oMi[i], d.v[i]);
    d.a_bias_world[i] = motionToParent(d.oMi[i], d.a_bias[i]);
  }
}

template <typename S>
Transform<S> framePose(const KinematicTree& tree, const TreeData<S>& d, int frame) {
  const Frame& fr = tree.frames()[static_cast<std::size_t>(frame)];
  return d.oMi[static_cast<std::size_t>(fr.body)] * fr.placement.template cast<S>();
}

template <typename S>
void frameJacobian(const KinematicTree& tree, const TreeData<S>& d, int frame,
                   Eigen::Ref<Eigen::Matrix<S, 6, Eigen::Dynamic>> J) {
  const Frame& fr = tree.frames()[static_cast<std::size_t>(frame)];
  const Vec3<S> pf = framePose(tree, d, frame).p;
  J.setZero();
  for (int j = fr.body; j >= 0; j = tree.bodies()[static_cast<std::size_t>(j)].parent) {
    const Body& b = tree.bodies()[static_cast<std::size_t>(j)];
    const Transform<S>& X = d.oMi[static_cast<std::size_t>(j)];
    if (b.joint == JointType::kRevolute) {
      const Vec3<S> w = X.R * b.axis.cast<S>();
      J.col(j).template head<3>() = w;
      J.col(j).template tail<3>() = w.cross(Vec3<S>(pf - X.p));
    } else {
      J.col(j).template tail<3>() = X.R * b.axis.cast<S>();
    }
  }
}

template <typename S>
Vec6<S> frameVelocity(const KinematicTree& tree, const TreeData<S>& d, int frame) {
  const Frame& fr = tree.frames()[static_cast<std::size_t>(frame)];
  const auto bi = static_cast<std::size_t>(fr.body);
  const Vec6<S>& vw = d.v_world[bi];  // at the world origin
  const Vec3<S> pf = d.oMi[bi].apply(fr.placement.p.template cast<S>());
  const Vec3<S> w = vw.template head<3>();
  Vec6<S> out;
  out.template head<3>() = w;
  out.template tail<3>() = Vec3<S>(vw.template tail<3>()) + w.cross(pf);
  return out;
}

template <typename S>
Vec6<S> frameJdotQdot(const KinematicTree& tree, const TreeData<S>& d, int frame) {
  const Frame& fr = tree.frames()[static_cast<std::size_t>(frame)];
  const auto bi = static_cast<std::size_t>(fr.body);
  const Vec6<S>& vw = d.v_world[bi];
  const Vec6<S>& aw = d.a_bias_world[bi];
  const Vec3<S> pf = d.oMi[bi].apply(fr.placement.p.template cast<S>());
  const Vec3<S> w = vw.template head<3>();
  const Vec3<S> alpha = aw.template head<3>();
  const Vec3<S> vp = Vec3<S>(vw.template tail<3>()) + w.cross(pf);
  // Spatial acceleration moved to the frame point, plus w x v: the classical acceleration.
  Vec6<S> out;
  out.template head<3>() = alpha;
  out.template tail<3>() = Vec3<S>(aw.template tail<3>()) + alpha.cross(pf) + w.cross(vp);
  return out;
}

template <typename S>
void rnea(const KinematicTree& tree, TreeData<S>& d, const Eigen::Ref<const VecX<S>>& q,
          const Eigen::Ref<const VecX<S>>& v, const Eigen::Ref<const VecX<S>>& a) {
  computePoses(tree, d, q);
  const auto& bodies = tree.bodies();
  Vec6<S> a_root = Vec6<S>::Zero();
  // The world accelerates upwards at -g: gravity enters every body through its acceleration.
  a_root.template tail<3>() = -tree.gravity().cast<S>();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const auto ii = static_cast<Eigen::Index>(i);
    const Vec6<S> s = motionSubspace<S>(b);
    const Vec6<S> vj = s * v(ii);
    if (b.parent < 0) {
      d.v[i] = vj;
      d.a[i] = motionToChild(d.liMi[i], a_root) + s * a(ii);
    } else {
      const auto p = static_cast<std::size_t>(b.parent);
      d.v[i] = motionToChild(d.liMi[i], d.v[p]) + vj;
      d.a[i] = motionToChild(d.liMi[i], d.a[p]) + s * a(ii) + crossMotion(d.v[i], vj);
    }
    const Inertia<S>& I = d.inertia[i];
    d.f[i] = I.apply(d.a[i]) + crossForce(d.v[i], I.apply(d.v[i]));
  }
  for (std::size_t k = bodies.size(); k-- > 0;) {
    const Body& b = bodies[k];
    d.tau(static_cast<Eigen::Index>(k)) = projectOnJoint<S>(b, d.f[k]);
    if (b.parent >= 0) d.f[static_cast<std::size_t>(b.parent)] += forceToParent(d.liMi[k], d.f[k]);
  }
}

// CRBA in world coordinates: each body's inertia is moved to the world once, composite inertias
// are then plain sums and M(j, k) = S_j . (Ic_k S_k) needs no transform along the chain.
template <typename S>
void worldInertiasAndAxes(const KinematicTree& tree, TreeData<S>& d) {
  const auto& bodies = tree.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const Transform<S>& X = d.oMi[i];
    if (b.massless) {
      d.Ic[i] = Inertia<S>();
    } else {
      d.Ic[i] = d.inertia[i].toParent(X);
    }
    Vec6<S>& s = d.S_world[i];
    const Vec3<S> axis = b.axis_index >= 0 ? Vec3<S>(X.R.col(b.axis_index))
                                           : Vec3<S>(X.R * b.axis.cast<S>());
    if (b.joint == JointType::kRevolute) {
      s.template head<3>() = axis;
      s.template tail<3>() = X.p.cross(axis);  // velocity of the point at the world origin
    } else {
      s.template head<3>().setZero();
      s.template tail<3>() = axis;
    }
  }
}

// Composite inertias (world frame, starting from the single-body ones) and M.
template <typename S>
void compositeMassMatrix(const KinematicTree& tree, TreeData<S>& d) {
  const auto& bodies = tree.bodies();
  d.M.setZero();  // entries between bodies on different branches stay zero
  for (std::size_t k = bodies.size(); k-- > 0;) {
    const auto kk = static_cast<Eigen::Index>(k);
    const Vec6<S> F = d.Ic[k].apply(d.S_world[k]);
    d.M(kk, kk) = d.S_world[k].dot(F);
    for (int j = bodies[k].parent; j >= 0; j = bodies[static_cast<std::size_t>(j)].parent) {
      const auto jj = static_cast<Eigen::Index>(j);
      d.M(jj, kk) = d.S_world[static_cast<std::size_t>(j)].dot(F);
      d.M(kk, jj) = d.M(jj, kk);
    }
    if (bodies[k].parent >= 0) d.Ic[static_cast<std::size_t>(bodies[k].parent)] += d.Ic[k];
  }
}

template <typename S>
void crba(const KinematicTree& tree, TreeData<S>& d, const Eigen::Ref<const VecX<S>>& q) {
  computePoses(tree, d, q);
  worldInertiasAndAxes(tree, d);
  compositeMassMatrix(tree, d);
}

template <typename S>
void computeAllTerms(const KinematicTree& tree, TreeData<S>& d, const Eigen::Ref<const VecX<S>>& q,
                     const Eigen::Ref<const VecX<S>>& v) {
  computePoses(tree, d, q);
  worldInertiasAndAxes(tree, d);
  const auto& bodies = tree.bodies();
  // World-frame recursion: no frame changes along the chain; the world's upward acceleration -g
  // is the same pure linear spatial acceleration for every body.
  Vec6<S> up = Vec6<S>::Zero();
  up.template tail<3>() = -tree.gravity().cast<S>();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const Vec6<S> vj = d.S_world[i] * v(static_cast<Eigen::Index>(i));
    if (b.parent < 0) {
      d.v_world[i] = vj;
      d.a_bias_world[i].setZero();
    } else {
      const auto p = static_cast<std::size_t>(b.parent);
      d.v_world[i] = d.v_world[p] + vj;
      d.a_bias_world[i] = d.a_bias_world[p] + crossMotion(d.v_world[i], vj);
    }
    if (b.massless) {
      d.f[i].setZero();
    } else {
      const Inertia<S>& I = d.Ic[i];
      d.f[i] = I.apply(Vec6<S>(d.a_bias_world[i] + up)) +
               crossForce(d.v_world[i], I.apply(d.v_world[i]));
    }
  }
  for (std::size_t k = bodies.size(); k-- > 0;) {
    d.tau(static_cast<Eigen::Index>(k)) = d.S_world[k].dot(d.f[k]);
    if (bodies[k].parent >= 0) d.f[static_cast<std::size_t>(bodies[k].parent)] += d.f[k];
  }
  compositeMassMatrix(tree, d);
}

// Explicit instantiation of every tree algorithm for one scalar. Each scalar is instantiated in
// its own translation unit (tree_algorithms.cpp, tree_algorithms_autodiff.cpp for the 40-direction
// AutoDiff, tree_algorithms_autodiff20.cpp for the per-tree TreeAutoDiff) so that the double
// path's fixed-size operations stay inlined.
#define OCTANE_INSTANTIATE_TREE(S)                                                              \
  template struct TreeData<S>;                                                                  \
  template void forwardKinematics<S>(const KinematicTree&, TreeData<S>&,                        \
                                     const Eigen::Ref<const VecX<S>>&);                         \
  template void forwardKinematics<S>(const KinematicTree&, TreeData<S>&,                        \
                                     const Eigen::Ref<const VecX<S>>&,                          \
                                     const Eigen::Ref<const VecX<S>>&);                         \
  template Transform<S> framePose<S>(const KinematicTree&, const TreeData<S>&, int);            \
  template void frameJacobian<S>(const KinematicTree&, const TreeData<S>&, int,                 \
                                 Eigen::Ref<Eigen::Matrix<S, 6, Eigen::Dynamic>>);              \
  template Vec6<S> frameVelocity<S>(const KinematicTree&, const TreeData<S>&, int);             \
  template Vec6<S> frameJdotQdot<S>(const KinematicTree&, const TreeData<S>&, int);             \
  template void rnea<S>(const KinematicTree&, TreeData<S>&, const Eigen::Ref<const VecX<S>>&,   \
                        const Eigen::Ref<const VecX<S>>&, const Eigen::Ref<const VecX<S>>&);    \
  template void crba<S>(const KinematicTree&, TreeData<S>&, const Eigen::Ref<const VecX<S>>&);  \
  template void computeAllTerms<S>(const KinematicTree&, TreeData<S>&,                          \
                                   const Eigen::Ref<const VecX<S>>&,                            \
                                   const Eigen::Ref<const VecX<S>>&);

}  // namespace octane::models::multibody
