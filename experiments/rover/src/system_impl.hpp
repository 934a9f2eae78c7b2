#pragma once
// Definitions of RoverSystem's scalar-generic evaluation, included by one .cpp per scalar type
// (see tree_algorithms_impl.hpp for why).

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "octane/core/error.hpp"
#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {
namespace rover_detail {

// Generalised force of u_i on the tree: rover wrench rotated from rover to world axes, torques.
template <typename S>
Eigen::Matrix<S, 10, 1> applyB(const S& psi,
                               const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>& u) {
  using std::cos;
  using std::sin;
  const S c = cos(psi);
  const S s = sin(psi);
  Eigen::Matrix<S, 10, 1> out;
  out(0) = c * u(0) - s * u(1);
  out(1) = s * u(0) + c * u(1);
  for (int k = 2; k < 10; ++k) out(k) = S(u(k));
  return out;
}

// A * B for a constant B. With an autodiff S the product is written out so that each term is
// variable-times-constant; in double Eigen's vectorised product is kept.
template <typename S>
mb::Mat3<S> timesConstant(const mb::Mat3<S>& A, const Eigen::Matrix3d& B) {
  if constexpr (std::is_same_v<S, double>) {
    return A * B;
  } else {
    mb::Mat3<S> out;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        out(r, c) = A(r, 0) * B(0, c) + A(r, 1) * B(1, c) + A(r, 2) * B(2, c);
    }
    return out;
  }
}

// The pose A * B for a constant B (same split as timesConstant).
template <typename S>
mb::Transform<S> composeConstant(const mb::Transform<S>& A, const mb::Transform<double>& B) {
  if constexpr (std::is_same_v<S, double>) {
    return A * B;
  } else {
    mb::Transform<S> out;
    out.R = timesConstant<S>(A.R, B.R);
    for (int r = 0; r < 3; ++r) {
      out.p(r) = A.R(r, 0) * B.p(0) + A.R(r, 1) * B.p(1) + A.R(r, 2) * B.p(2) + A.p(r);
    }
    return out;
  }
}

// Classical acceleration of the load (dOmega; CoM acceleration) implied by grasp L's motion.
template <typename S>
mb::Vec6<S> loadAccelerationFromGrasp(const RoverSystemTerms<S>& t,
                                      const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& qdd_L) {
  const RoverArmTerms<S>& a = t.arm[0];
  const mb::Vec6<S> acc = a.J * qdd_L + a.Jdot_qdot;
  const mb::Vec3<S> w = t.load_twist.template head<3>();
  const mb::Vec3<S> dw = acc.template head<3>();
  const mb::Vec3<S> d = a.ee.p - t.load_pose.p;  // from the CoM to grasp L
  mb::Vec6<S> out;
  out.template head<3>() = dw;
  out.template tail<3>() = mb::Vec3<S>(acc.template tail<3>()) - dw.cross(d) - w.cross(w.cross(d));
  return out;
}

}  // namespace rover_detail

template <typename S>
void RoverSystem::evaluateTerms(const Eigen::Ref<const Eigen::Matrix<S, 40, 1>>& y,
                                RoverSystemTerms<S>& t) const {
  for (int i = 0; i < 2; ++i) {
    computeRoverArmTerms<S>(arm(i), t.arm[static_cast<std::size_t>(i)],
                            y.template segment<10>(armCoordinates(i)),
                            y.template segment<10>(armRates(i)));
  }
  evaluateLoadTerms<S>(t.arm[0].ee, t.arm[0].ee_twist, t.arm[1].ee, t.arm[1].ee_twist, t);
}

template <typename S>
void RoverSystem::evaluateLoadTerms(const mb::Transform<S>& ee_L, const mb::Vec6<S>& twist_L,
                                    const mb::Transform<S>& ee_R, const mb::Vec6<S>& twist_R,
                                    RoverSystemTerms<S>& t) const {
  t.load_pose = rover_detail::composeConstant<S>(ee_L, params_.grasp_L.inverse());
  const mb::Mat3<S>& R = t.load_pose.R;
  const mb::Vec3<S> w = twist_L.template head<3>();
  const mb::Vec3<S> dL = ee_L.p - t.load_pose.p;
  t.load_twist.template head<3>() = w;
  t.load_twist.template tail<3>() = mb::Vec3<S>(twist_L.template tail<3>()) - w.cross(dL);
  const mb::Mat3<S> I_w = rover_detail::timesConstant<S>(R, load_I_com_) * R.transpose();
  const S m = S(params_.load_mass);
  t.Mt.setZero();
  t.Mt.template topLeftCorner<3, 3>() = I_w;
  t.Mt.template bottomRightCorner<3, 3>() = m * mb::Mat3<S>::Identity();
  t.Mt_inv.setZero();
  t.Mt_inv.template topLeftCorner<3, 3>() =
      rover_detail::timesConstant<S>(R, load_I_com_.inverse()) * R.transpose();
  t.Mt_inv.template bottomRightCorner<3, 3>() = (S(1) / m) * mb::Mat3<S>::Identity();
  t.bt.template head<3>() = w.cross(mb::Vec3<S>(I_w * w));
  t.bt.template tail<3>() = mb::Vec3<S>(S(0), S(0), m * S(params_.gravity));
  for (std::size_t i = 0; i < 2; ++i) {
    const mb::Transform<double>& g = i == 0 ? params_.grasp_L : params_.grasp_R;
    const mb::Transform<S> desired = rover_detail::composeConstant<S>(t.load_pose, g);
    const mb::Vec3<S> d = desired.p - t.load_pose.p;
    t.GammaT[i].setIdentity();
    t.GammaT[i].template bottomLeftCorner<3, 3>() = -mb::skew<S>(d);
    t.GammaT_dot_twist[i].template head<3>().setZero();
    t.GammaT_dot_twist[i].template tail<3>() = w.cross(mb::Vec3<S>(w.cross(d)));
    const mb::Transform<S>& ee = i == 0 ? ee_L : ee_R;
    const mb::Vec6<S>& twist = i == 0 ? twist_L : twist_R;
    t.position_error[i].template head<3>() =
        mb::rotationLog<S>(mb::Mat3<S>(ee.R * desired.R.transpose()));
    t.position_error[i].template tail<3>() = ee.p - desired.p;
    t.velocity_error[i] = twist - t.GammaT[i] * t.load_twist;
  }
}

template <typename S>
void RoverSystem::evaluate(const Eigen::Ref<const Eigen::Matrix<S, 40, 1>>& y,
                           const Eigen::Ref<const Eigen::Matrix<double, 20, 1>>& u,
                           RoverSystemTerms<S>& t) const {
  evaluateTerms<S>(y, t);
  const S wn = S(params_.stabilisation_frequency);
  std::array<Eigen::Matrix<S, 10, 1>, 2> a0;
  Eigen::Matrix<S, 12, 1> rhs;
  const mb::Vec6<S> a0_t = -(t.Mt_inv * t.bt);
  for (std::size_t i = 0; i < 2; ++i) {
    const RoverArmTerms<S>& a = t.arm[i];
    t.G_llt[i].compute(a.G);
    if (t.G_llt[i].info() != Eigen::Success) {
      throw Error("rover system: mass matrix of rover-arm " + arm(static_cast<int>(i)).name() +
                  " is not positive definite");
    }
    t.Ginv_Jt[i] = t.G_llt[i].solve(a.J.transpose());
    const auto ui = u.template segment<10>(armInputs(i));
    a0[i] = t.G_llt[i].solve(rover_detail::applyB<S>(y(roverPose(i, 2)), ui) - a.c);
    // Acceleration-level loop closure with Baumgarte terms: J qdd - GammaT dV = b_c.
    const mb::Vec6<S> b_c = -a.Jdot_qdot + t.GammaT_dot_twist[i] - S(2) * wn * t.velocity_error[i] -
                            wn * wn * t.position_error[i];
    rhs.template segment<6>(6 * static_cast<Eigen::Index>(i)) =
        a.J * a0[i] - t.GammaT[i] * a0_t - b_c;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t j = 0; j < 2; ++j) {
      mb::Mat6<S> block = t.GammaT[i] * t.Mt_inv * t.GammaT[j].transpose();
      if (i == j) block += t.arm[i].J * t.Ginv_Jt[i];
      t.schur.template block<6, 6>(6 * static_cast<Eigen::Index>(i),
                                   6 * static_cast<Eigen::Index>(j)) = block;
    }
  }
  t.schur_llt.compute(t.schur);
  const auto Ld = t.schur_llt.matrixLLT().diagonal();
  double dmin = valueOf(Ld(0)), dmax = dmin;
  for (int k = 1; k < 12; ++k) {
    dmin = std::min(dmin, valueOf(Ld(k)));
    dmax = std::max(dmax, valueOf(Ld(k)));
  }
  if (t.schur_llt.info() != Eigen::Success || !(dmin * dmin > 1e-12 * dmax * dmax)) {
    throw Error(
        "rover system: singular grasp configuration (the loop-closure constraint Jacobian has "
        "lost rank: both arms are singular along a common load direction)");
  }
  t.Q = t.schur_llt.solve(rhs);
  mb::Vec6<S> load_force = mb::Vec6<S>::Zero();
  for (std::size_t i = 0; i < 2; ++i) {
    const auto Qi = t.Q.template segment<6>(6 * static_cast<Eigen::Index>(i));
    t.qdd.template segment<10>(armCoordinates(i)) = a0[i] - t.Ginv_Jt[i] * Qi;
    load_force += t.GammaT[i].transpose() * Qi;
  }
  t.load_acc = a0_t + t.Mt_inv * load_force;
}

}  // namespace octane::experiments
