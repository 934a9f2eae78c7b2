// RoverSystem::calcDiff's state derivatives without differentiating the KKT solve.
//
// The KKT system K z = b, z = (qdd_L, qdd_R, load_acc, Q), has the rows
//   G_i qdd_i + J_i^T Q_i = B_i u_i - c_i                         (robot i)
//   Mt load_acc - sum_i GammaT_i^T Q_i = -bt                        (load)
//   J_i qdd_i - GammaT_i load_acc = b_c_i                           (loop closure i)
// Differentiating at the solution, K dz = db - dK z: the right-hand side is the derivative of each
// row's residual with the solution z held fixed. Robot i's rows depend only on its own 20 states,
// the load rows only on arm L's (the load pose is defined by grasp L), and loop closure R on both.
// So each tree runs once in a 20-direction autodiff scalar (RNEA at qdd_i with the contact wrench,
// which is G_i qdd_i + c_i + J_i^T Q_i without forming G_i), the load terms once over arm L's
// states, loop closure R once more over arm R's (with the load fixed), and the
// 40 right-hand sides go through the factorisation doCalc already made, in double.

#include <array>
#include <cmath>
#include <cstddef>

#include "octane/models/multibody/kinematic_tree.hpp"
#include "octane/experiments/rover/system.hpp"
#include "system_impl.hpp"

namespace octane::experiments {
namespace {

using AD = ArmAutoDiff;

// Columns of the per-arm derivatives (q_i, qdot_i) in y: where local block b of 10 columns goes.
constexpr std::array<int, 4> kStateColumn{0, 20, 10, 30};

// Residual row of the loop closure (with the solution held fixed), except for -J_i qdd_i -
// Jdot_i qdot_i, which the caller subtracts when arm i is the differentiated one.
void loopResidual(const RoverSystemTerms<AD>& a, std::size_t i, const mb::Vec6<double>& dV,
                  double wn, Eigen::Matrix<AD, 6, 1>& r) {
  for (int k = 0; k < 6; ++k) {
    AD s = a.GammaT_dot_twist[i](k) - (2.0 * wn) * a.velocity_error[i](k) -
           (wn * wn) * a.position_error[i](k);
    for (int c = 0; c < 6; ++c) s += a.GammaT[i](k, c) * dV(c);
    r(k) = s;
  }
}

// Derivatives of the wheel spin terms g = M_w(psi) a + c_w(psi, qd) on (x, y, psi) with the base
// acceleration a held fixed (wheelSpinTerms: M_w = T^T K T, c_w = qd_2 dM qd - 1/2 e_2 qd^T dM qd,
// dM = dM_w/dpsi, symmetric). Written out in double: these 3x3 terms are cheaper than a pass in
// either autodiff scalar.
void wheelSpinDerivatives(const Eigen::Matrix3d& K, double psi, const Eigen::Vector3d& qd,
                          const Eigen::Vector3d& a, Eigen::Vector3d& dg_dpsi,
                          Eigen::Matrix3d& dg_dqd) {
  const double c = std::cos(psi);
  const double s = std::sin(psi);
  Eigen::Matrix3d T = Eigen::Matrix3d::Zero();  // and its first two derivatives in psi
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  T << c, s, 0, -s, c, 0, 0, 0, 1;
  D << -s, c, 0, -c, -s, 0, 0, 0, 0;
  E << -c, -s, 0, s, -c, 0, 0, 0, 0;
  const Eigen::Matrix3d dM = D.transpose() * K * T + T.transpose() * K * D;
  const Eigen::Matrix3d d2M =
      E.transpose() * K * T + 2.0 * (D.transpose() * K * D) + T.transpose() * K * E;
  const Eigen::Vector3d dMqd = dM * qd;
  const Eigen::Vector3d d2Mqd = d2M * qd;
  dg_dpsi = dM * a + qd(2) * d2Mqd;
  dg_dpsi(2) -= 0.5 * qd.dot(d2Mqd);
  dg_dqd = qd(2) * dM;
  dg_dqd.col(2) += dMqd;
  dg_dqd.row(2) -= dMqd.transpose();
}

}  // namespace

void RoverSystem::stateDerivatives(const VectorCRef& x, const VectorCRef& u,
                                   RoverSystemData& d) const {
  const RoverSystemTerms<double>& t = d.terms;
  RoverSystemTerms<AD>& a = d.tree_ad;
  const double wn = params_.stabilisation_frequency;
  const mb::Vec6<double>& dV = t.load_acc;
  std::array<mb::Vec6<AD>, 2> ee_acc;  // J_i qdd_i + Jdot_i qdot_i, world axes

  // Robot rows: d(B_i u_i - G_i qdd_i - c_i - J_i^T Q_i) over (q_i, qdot_i).
  for (std::size_t i = 0; i < 2; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    const RoverArm& ra = arm(static_cast<int>(i));
    const mb::KinematicTree& tree = ra.tree();
    RoverArmTerms<AD>& at = a.arm[i];
    for (int k = 0; k < 10; ++k) {
      d.q_ad[i](k) = AD(x(armCoordinates(ii) + k), ArmAutoDiff::DerType::Unit(k));
      d.v_ad[i](k) = AD(x(armRates(ii) + k), ArmAutoDiff::DerType::Unit(10 + k));
      d.qdd_ad[i](k) = AD(t.qdd(armCoordinates(ii) + k));
    }
    mb::rnea<AD>(tree, at.tree, d.q_ad[i], d.v_ad[i], d.qdd_ad[i]);
    const int ee = ra.endEffectorFrame();
    mb::frameJacobian<AD>(tree, at.tree, ee, at.J);
    at.ee = mb::framePose<AD>(tree, at.tree, ee);
    // End-effector twist and acceleration from RNEA's body-frame recursion (frameVelocity and
    // frameJdotQdot read world-frame quantities that only forwardKinematics/computeAllTerms fill).
    const mb::Frame& fr = tree.frames()[static_cast<std::size_t>(ee)];
    const auto bi = static_cast<std::size_t>(fr.body);
    const mb::Mat3<AD>& R = at.tree.oMi[bi].R;
    const mb::Vec3<AD> pf = fr.placement.p.cast<AD>();
    const mb::Vec3<AD> w = at.tree.v[bi].head<3>();
    const mb::Vec3<AD> vp = mb::Vec3<AD>(at.tree.v[bi].tail<3>()) + w.cross(pf);
    const mb::Vec3<AD> alpha = at.tree.a[bi].head<3>();
    const mb::Vec3<AD> acc = mb::Vec3<AD>(at.tree.a[bi].tail<3>()) + alpha.cross(pf) + w.cross(vp);
    at.ee_twist.head<3>() = R * w;
    at.ee_twist.tail<3>() = R * vp;
    ee_acc[i].head<3>() = R * alpha;
    // RNEA accelerates the world upwards by -gravity; take that back out.
    ee_acc[i].tail<3>() = R * acc + tree.gravity().cast<AD>();

    const auto Qi = t.Q.segment<6>(6 * ii);
    const Eigen::Matrix<AD, 10, 1> Bu =
        rover_detail::applyB<AD>(d.q_ad[i](2), u.segment<10>(armInputs(ii)));
    for (int k = 0; k < 10; ++k) {
      AD r = Bu(k) - at.tree.tau(k);
      for (int c = 0; c < 6; ++c) r -= at.J(c, k) * Qi(c);
      d.dres_q[i].row(k) = r.derivatives().transpose();
    }
    // Wheel spin inertia on (x, y, psi).
    Eigen::Vector3d dg_dpsi;
    Eigen::Matrix3d dg_dqd;
    wheelSpinDerivatives(ra.drive().spinInertiaMatrix(), x(roverPose(ii, 2)),
                         x.segment<3>(armRates(ii)), t.qdd.segment<3>(armCoordinates(ii)), dg_dpsi,
                         dg_dqd);
    d.dres_q[i].block<3, 1>(0, 2) -= dg_dpsi;
    d.dres_q[i].block<3, 3>(0, 10) -= dg_dqd;
    d.Ginv_dres_q[i] = t.G_llt[i].solve(d.dres_q[i]);
  }

  // Load and loop-closure rows over arm L's states (arm R's end-effector held fixed).
  const mb::Transform<AD> ee_R = t.arm[1].ee.cast<AD>();
  const mb::Vec6<AD> twist_R = t.arm[1].ee_twist.cast<AD>();
  evaluateLoadTerms<AD>(a.arm[0].ee, a.arm[0].ee_twist, ee_R, twist_R, a);
  for (int k = 0; k < 6; ++k) {
    AD r = -a.bt(k);
    for (int c = 0; c < 6; ++c) r -= a.Mt(k, c) * dV(c);
    for (std::size_t i = 0; i < 2; ++i) {
      for (int c = 0; c < 6; ++c) {
        r += a.GammaT[i](c, k) * t.Q(6 * static_cast<Eigen::Index>(i) + c);
      }
    }
    d.dres_load.row(k) = r.derivatives().transpose();
  }
  Eigen::Matrix<AD, 6, 1> r6;
  for (std::size_t i = 0; i < 2; ++i) {
    loopResidual(a, i, dV, wn, r6);
    if (i == 0) r6 -= ee_acc[0];
    for (int k = 0; k < 6; ++k) {
      d.dres_loop.block<1, 20>(6 * static_cast<Eigen::Index>(i) + k, 0) =
          r6(k).derivatives().transpose();
    }
  }
  // Loop closure R over arm R's states. The load, hence the desired grasp pose, GammaT_R and its
  // rate, is held fixed: only arm R's end-effector pose, twist and acceleration vary.
  const mb::Transform<double> desired = t.load_pose * params_.grasp_R;
  const Eigen::Matrix3d Rd_t = desired.R.transpose();
  const mb::Transform<AD>& ee_R_ad = a.arm[1].ee;
  mb::Mat3<AD> Rerr;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      Rerr(r, c) = ee_R_ad.R(r, 0) * Rd_t(0, c) + ee_R_ad.R(r, 1) * Rd_t(1, c) +
                   ee_R_ad.R(r, 2) * Rd_t(2, c);
    }
  }
  const mb::Vec3<AD> rot_err = mb::rotationLog<AD>(Rerr);
  for (int k = 0; k < 6; ++k) {
    const AD& pos_err = k < 3 ? rot_err(k) : ee_R_ad.p(k - 3);  // constants drop out
    const AD r = -ee_acc[1](k) - (2.0 * wn) * a.arm[1].ee_twist(k) - (wn * wn) * pos_err;
    d.dres_loop.block<1, 20>(6 + k, 20) = r.derivatives().transpose();
  }
  d.dres_loop.block<6, 20>(0, 20).setZero();

  // K dz = r by the Schur complement, as in evaluate():
  //   schur dQ = J_i G_i^-1 r_q,i - GammaT_i Mt^-1 r_load - r_loop,i,
  //   dqdd_i = G_i^-1 r_q,i - G_i^-1 J_i^T dQ_i.
  d.dQ_local = -d.dres_loop;
  const Eigen::Matrix<double, 6, 20> Mt_inv_r = t.Mt_inv * d.dres_load;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    d.dQ_local.block<6, 20>(6 * ii, 20 * ii).noalias() += t.arm[i].J * d.Ginv_dres_q[i];
    d.dQ_local.block<6, 20>(6 * ii, 0).noalias() -= t.GammaT[i] * Mt_inv_r;
  }
  t.schur_llt.solveInPlace(d.dQ_local);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    auto rows = d.dqdd_local.middleRows<10>(armCoordinates(ii));
    rows.noalias() = -t.Ginv_Jt[i] * d.dQ_local.middleRows<6>(6 * ii);
    rows.middleCols<20>(20 * ii) += d.Ginv_dres_q[i];
  }

  d.fx.setZero();
  d.fx.topRightCorner<kNq, kNq>().setIdentity();
  for (std::size_t b = 0; b < 4; ++b) {
    const auto col = static_cast<Eigen::Index>(kStateColumn[b]);
    const auto local = static_cast<Eigen::Index>(10 * b);
    d.fx.block<kNq, 10>(kNq, col) = d.dqdd_local.middleCols<10>(local);
    d.dQ_dy.middleCols<10>(col) = d.dQ_local.middleCols<10>(local);
  }
}

}  // namespace octane::experiments
