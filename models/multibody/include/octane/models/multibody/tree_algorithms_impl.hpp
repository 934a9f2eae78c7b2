#pragma once
/// @file
/// Definitions of the tree algorithms of kinematic_tree.hpp, for instantiating them in a scalar of
/// your own. The library instantiates double and AutoDiffScalarN<kTreeAutoDiffChunk>; a model that
/// needs another scalar (e.g. an autodiff scalar with as many directions as its state) includes
/// this header in one .cpp file of its own, at global scope:
/// @code
///   #include "octane/core/autodiff.hpp"
///   #include "octane/models/multibody/tree_algorithms_impl.hpp"
///   OCTANE_INSTANTIATE_TREE(octane::AutoDiffScalarN<40>)
/// @endcode
/// One translation unit per scalar keeps GCC's inliner within its growth limits (the autodiff
/// instantiations are large), so that the double path's small fixed-size operations stay inlined.
/// Include it nowhere else: every includer compiles the whole of the algorithms.

#include <type_traits>

#include "octane/models/multibody/kinematic_tree.hpp"

namespace octane::models::multibody {
namespace tree_detail {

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
// (every joint of a DH chain or planar base) take a short path. The placement stays in double:
// with an autodiff S, constant-times-variable products cost half of variable-times-variable ones.
template <typename S>
void placedJoint(const Body& b, const Transform<double>& P, const S& q, Transform<S>& out) {
  using std::cos;
  using std::sin;
  if (b.joint == JointType::kPrismatic) {
    out.R = P.R.cast<S>();
    if (b.axis_index >= 0) {
      for (int r = 0; r < 3; ++r) out.p(r) = q * P.R(r, b.axis_index) + P.p(r);
    } else {
      const Eigen::Vector3d axis = P.R * b.axis;
      for (int r = 0; r < 3; ++r) out.p(r) = q * axis(r) + P.p(r);
    }
    return;
  }
  out.p = P.p.cast<S>();
  if (b.axis_index >= 0) {
    // Rotation about axis k mixes the other two columns of P.R.
    const int k = b.axis_index;
    const int i = (k + 1) % 3;
    const int j = (k + 2) % 3;
    const S c = cos(q);
    const S s = sin(q);
    if constexpr (std::is_same_v<S, double>) {  // vectorised column operations
      out.R.col(k) = P.R.col(k);
      out.R.col(i) = c * P.R.col(i) + s * P.R.col(j);
      out.R.col(j) = c * P.R.col(j) - s * P.R.col(i);
    } else {
      for (int r = 0; r < 3; ++r) {
        out.R(r, k) = S(P.R(r, k));
        out.R(r, i) = c * P.R(r, i) + s * P.R(r, j);
        out.R(r, j) = c * P.R(r, j) - s * P.R(r, i);
      }
    }
  } else {
    out.R.noalias() = P.R.cast<S>() * axisRotation<S>(b.axis, q);
  }
}

// m += S_joint * x, the joint's motion (x a rate or an acceleration).
template <typename S>
void addJointMotion(const Body& b, const S& x, Vec6<S>& m) {
  const int off = b.joint == JointType::kRevolute ? 0 : 3;
  if (b.axis_index >= 0) {
    m(off + b.axis_index) += x;
  } else {
    for (int r = 0; r < 3; ++r) m(off + r) += b.axis(r) * x;
  }
}

// crossMotion(v, S_joint * x) without forming the joint motion.
template <typename S>
Vec6<S> crossJointMotion(const Body& b, const Vec6<S>& v, const S& x) {
  if (b.axis_index < 0) {
    Vec6<S> m = Vec6<S>::Zero();
    addJointMotion<S>(b, x, m);
    return crossMotion(v, m);
  }
  // (u x e_k) has entries u_j at i and -u_i at j, with (k, i, j) cyclic.
  const int k = b.axis_index;
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  Vec6<S> out = Vec6<S>::Zero();
  if (b.joint == JointType::kRevolute) {
    out(i) = v(j) * x;
    out(j) = -v(i) * x;
    out(3 + i) = v(3 + j) * x;
    out(3 + j) = -v(3 + i) * x;
  } else {
    out(3 + i) = v(j) * x;
    out(3 + j) = -v(i) * x;
  }
  return out;
}

// I v for an inertia in double and a motion in S (body-frame RNEA: inertias are constant).
template <typename S>
Vec6<S> applyInertia(const Inertia<double>& I, const Vec6<S>& v) {
  Vec6<S> out;
  const Eigen::Vector3d& h = I.h;
  // tail: m lin + w x h; head: Ibar w + h x lin.
  out(3) = I.m * v(3) + (v(1) * h(2) - v(2) * h(1));
  out(4) = I.m * v(4) + (v(2) * h(0) - v(0) * h(2));
  out(5) = I.m * v(5) + (v(0) * h(1) - v(1) * h(0));
  for (int r = 0; r < 3; ++r) {
    out(r) = I.Ibar(r, 0) * v(0) + I.Ibar(r, 1) * v(1) + I.Ibar(r, 2) * v(2);
  }
  out(0) += h(1) * v(5) - h(2) * v(4);
  out(1) += h(2) * v(3) - h(0) * v(5);
  out(2) += h(0) * v(4) - h(1) * v(3);
  return out;
}

// The transforms of a body in its parent factor as liMi = placement * joint(q). With an
// axis-aligned joint the joint part only mixes two coordinates (revolute, by c = cos q and
// s = sin q) or shifts along one (prismatic), and the placement part is constant (double): both
// are cheaper than the full product with liMi when S is an autodiff scalar.

// m in the parent frame, expressed in the joint frame: motionToChild(placement, m).
template <typename S>
Vec6<S> motionToChildConstant(const Transform<double>& X, const Vec6<S>& m) {
  Vec6<S> out;
  Vec3<S> v;  // v + w x p
  v(0) = m(3) + (m(1) * X.p(2) - m(2) * X.p(1));
  v(1) = m(4) + (m(2) * X.p(0) - m(0) * X.p(2));
  v(2) = m(5) + (m(0) * X.p(1) - m(1) * X.p(0));
  for (int c = 0; c < 3; ++c) {
    out(c) = X.R(0, c) * m(0) + X.R(1, c) * m(1) + X.R(2, c) * m(2);
    out(3 + c) = X.R(0, c) * v(0) + X.R(1, c) * v(1) + X.R(2, c) * v(2);
  }
  return out;
}

// A force in the joint frame expressed in the parent frame: forceToParent(placement, f).
template <typename S>
Vec6<S> forceToParentConstant(const Transform<double>& X, const Vec6<S>& f) {
  Vec6<S> out;
  for (int r = 0; r < 3; ++r) {
    out(3 + r) = X.R(r, 0) * f(3) + X.R(r, 1) * f(4) + X.R(r, 2) * f(5);
    out(r) = X.R(r, 0) * f(0) + X.R(r, 1) * f(1) + X.R(r, 2) * f(2);
  }
  out(0) += X.p(1) * out(5) - X.p(2) * out(4);
  out(1) += X.p(2) * out(3) - X.p(0) * out(5);
  out(2) += X.p(0) * out(4) - X.p(1) * out(3);
  return out;
}

// In place: m (joint frame before the joint moves) expressed in the body frame, for an
// axis-aligned joint k with (k, i, j) cyclic.
template <typename S>
void jointMotionToChild(const Body& b, const S& c, const S& s, const S& q, Vec6<S>& m) {
  const int k = b.axis_index;
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  if (b.joint == JointType::kRevolute) {
    for (int off = 0; off < 6; off += 3) {
      const S ui = m(off + i);
      m(off + i) = c * ui + s * m(off + j);
      m(off + j) = c * m(off + j) - s * ui;
    }
  } else {  // v += w x (q e_k)
    m(3 + i) += m(j) * q;
    m(3 + j) -= m(i) * q;
  }
}

// In place: f in the body frame expressed in the joint frame before the joint moves.
template <typename S>
void jointForceToParent(const Body& b, const S& c, const S& s, const S& q, Vec6<S>& f) {
  const int k = b.axis_index;
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  if (b.joint == JointType::kRevolute) {
    for (int off = 0; off < 6; off += 3) {
      const S ui = f(off + i);
      f(off + i) = c * ui - s * f(off + j);
      f(off + j) = s * ui + c * f(off + j);
    }
  } else {  // n += (q e_k) x force
    f(i) -= f(3 + j) * q;
    f(j) += f(3 + i) * q;
  }
}

template <typename S>
void computePoses(const KinematicTree& tree, TreeData<S>& d, const Eigen::Ref<const VecX<S>>& q) {
  const auto& bodies = tree.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const S& qi = q(static_cast<Eigen::Index>(i));
    placedJoint<S>(b, b.placement, qi, d.liMi[i]);
    if (b.parent < 0) {
      d.oMi[i] = d.liMi[i];
      continue;
    }
    const Transform<S>& Xp = d.oMi[static_cast<std::size_t>(b.parent)];
    // In double, Eigen's vectorised 3x3 product is the faster way.
    if (std::is_same_v<S, double> || b.axis_index < 0) {
      d.oMi[i] = Xp * d.liMi[i];
      continue;
    }
    // oMi = (parent pose * placement) * joint(q): the first product is by a constant, the joint
    // then mixes two columns or shifts along one.
    Transform<S>& X = d.oMi[i];
    const Transform<double>& P = b.placement;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        X.R(r, c) = Xp.R(r, 0) * P.R(0, c) + Xp.R(r, 1) * P.R(1, c) + Xp.R(r, 2) * P.R(2, c);
      }
      X.p(r) = Xp.R(r, 0) * P.p(0) + Xp.R(r, 1) * P.p(1) + Xp.R(r, 2) * P.p(2) + Xp.p(r);
    }
    const int k = b.axis_index;
    if (b.joint == JointType::kRevolute) {
      using std::cos;
      using std::sin;
      const int ci = (k + 1) % 3;
      const int cj = (k + 2) % 3;
      const S c = cos(qi);
      const S s = sin(qi);
      for (int r = 0; r < 3; ++r) {
        const S xi = X.R(r, ci);
        X.R(r, ci) = c * xi + s * X.R(r, cj);
        X.R(r, cj) = c * X.R(r, cj) - s * xi;
      }
    } else {
      for (int r = 0; r < 3; ++r) X.p(r) += X.R(r, k) * qi;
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

}  // namespace tree_detail

using namespace tree_detail;  // the helpers, for the definitions below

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
  const Transform<S>& X = d.oMi[static_cast<std::size_t>(fr.body)];
  if constexpr (std::is_same_v<S, double>) {
    return X * fr.placement;
  } else {  // by the constant placement term by term (see placedJoint)
    Transform<S> out;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        out.R(r, c) = X.R(r, 0) * fr.placement.R(0, c) + X.R(r, 1) * fr.placement.R(1, c) +
                      X.R(r, 2) * fr.placement.R(2, c);
      }
      out.p(r) = X.R(r, 0) * fr.placement.p(0) + X.R(r, 1) * fr.placement.p(1) +
                 X.R(r, 2) * fr.placement.p(2) + X.p(r);
    }
    return out;
  }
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
    const Vec3<S> axis =
        b.axis_index >= 0 ? Vec3<S>(X.R.col(b.axis_index)) : Vec3<S>(X.R * b.axis.cast<S>());
    if (b.joint == JointType::kRevolute) {
      J.col(j).template head<3>() = axis;
      J.col(j).template tail<3>() = axis.cross(Vec3<S>(pf - X.p));
    } else {
      J.col(j).template tail<3>() = axis;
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
  using std::cos;
  using std::sin;
  computePoses(tree, d, q);
  const auto& bodies = tree.bodies();
  Vec6<S> a_root = Vec6<S>::Zero();
  // The world accelerates upwards at -g: gravity enters every body through its acceleration.
  a_root.template tail<3>() = -tree.gravity().cast<S>();
  // Parent motions go to the child by liMi = placement * joint(q) in two steps (see
  // motionToChildConstant); only joints off the coordinate axes take liMi as a whole.
  auto toChild = [&](const Body& b, std::size_t i, const S& c, const S& s, const Vec6<S>& m) {
    if (b.axis_index < 0) return motionToChild(d.liMi[i], m);
    Vec6<S> out = motionToChildConstant<S>(b.placement, m);
    jointMotionToChild<S>(b, c, s, q(static_cast<Eigen::Index>(i)), out);
    return out;
  };
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const auto ii = static_cast<Eigen::Index>(i);
    const bool rotates = b.axis_index >= 0 && b.joint == JointType::kRevolute;
    const S c = rotates ? S(cos(q(ii))) : S(1);
    const S s = rotates ? S(sin(q(ii))) : S(0);
    if (b.parent < 0) {
      d.v[i].setZero();
      d.a[i] = toChild(b, i, c, s, a_root);
    } else {
      const auto p = static_cast<std::size_t>(b.parent);
      d.v[i] = toChild(b, i, c, s, d.v[p]);
      d.a[i] = toChild(b, i, c, s, d.a[p]);
    }
    addJointMotion<S>(b, v(ii), d.v[i]);
    // v_i x (S qd_i) with the updated v_i: its own joint term crosses out.
    d.a[i] += crossJointMotion<S>(b, d.v[i], v(ii));
    addJointMotion<S>(b, a(ii), d.a[i]);
    if (b.massless) {
      d.f[i].setZero();
    } else {
      d.f[i] = applyInertia<S>(b.inertia, d.a[i]) +
               crossForce(d.v[i], applyInertia<S>(b.inertia, d.v[i]));
    }
  }
  for (std::size_t k = bodies.size(); k-- > 0;) {
    const Body& b = bodies[k];
    const auto kk = static_cast<Eigen::Index>(k);
    d.tau(kk) = projectOnJoint<S>(b, d.f[k]);
    if (b.parent < 0) continue;
    Vec6<S>& fp = d.f[static_cast<std::size_t>(b.parent)];
    if (b.axis_index < 0) {
      fp += forceToParent(d.liMi[k], d.f[k]);
      continue;
    }
    const bool rotates = b.joint == JointType::kRevolute;
    const S c = rotates ? S(cos(q(kk))) : S(1);
    const S s = rotates ? S(sin(q(kk))) : S(0);
    Vec6<S> f = d.f[k];
    jointForceToParent<S>(b, c, s, q(kk), f);
    fp += forceToParentConstant<S>(b.placement, f);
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
    const Vec3<S> axis =
        b.axis_index >= 0 ? Vec3<S>(X.R.col(b.axis_index)) : Vec3<S>(X.R * b.axis.cast<S>());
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

}  // namespace octane::models::multibody

// Explicit instantiation of every tree algorithm for one scalar S. Use it at global scope: it opens
// octane::models::multibody itself, so S must be a name valid there (fully qualified).
#define OCTANE_INSTANTIATE_TREE(S)                                                             \
  namespace octane::models::multibody {                                                        \
  template struct TreeData<S>;                                                                 \
  template void forwardKinematics<S>(const KinematicTree&, TreeData<S>&,                       \
                                     const Eigen::Ref<const VecX<S>>&);                        \
  template void forwardKinematics<S>(const KinematicTree&, TreeData<S>&,                       \
                                     const Eigen::Ref<const VecX<S>>&,                         \
                                     const Eigen::Ref<const VecX<S>>&);                        \
  template Transform<S> framePose<S>(const KinematicTree&, const TreeData<S>&, int);           \
  template void frameJacobian<S>(const KinematicTree&, const TreeData<S>&, int,                \
                                 Eigen::Ref<Eigen::Matrix<S, 6, Eigen::Dynamic>>);             \
  template Vec6<S> frameVelocity<S>(const KinematicTree&, const TreeData<S>&, int);            \
  template Vec6<S> frameJdotQdot<S>(const KinematicTree&, const TreeData<S>&, int);            \
  template void rnea<S>(const KinematicTree&, TreeData<S>&, const Eigen::Ref<const VecX<S>>&,  \
                        const Eigen::Ref<const VecX<S>>&, const Eigen::Ref<const VecX<S>>&);   \
  template void crba<S>(const KinematicTree&, TreeData<S>&, const Eigen::Ref<const VecX<S>>&); \
  template void computeAllTerms<S>(const KinematicTree&, TreeData<S>&,                         \
                                   const Eigen::Ref<const VecX<S>>&,                           \
                                   const Eigen::Ref<const VecX<S>>&);                          \
  }  // namespace octane::models::multibody
