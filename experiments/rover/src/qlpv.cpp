#include "octane/experiments/rover/qlpv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "octane/core/error.hpp"

namespace octane::experiments {
namespace {

using Mat6d = Eigen::Matrix<double, 6, 6>;
using Vec6d = Eigen::Matrix<double, 6, 1>;
using Mat3d = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

// Takes a C string so that the check itself does not allocate on the hot path.
void requireShapeOf(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index er,
                    Eigen::Index ec) {
  if (rows != er || cols != ec) {
    throw Error(std::string(what) + ": expected shape " + std::to_string(er) + "x" +
                std::to_string(ec) + ", got " + std::to_string(rows) + "x" + std::to_string(cols));
  }
}

// Spatial force cross product as a matrix: crf(v) f = v x* f.
Mat6d crossForceMatrix(const Vec6d& v) {
  const Mat3d w = mb::skew<double>(Vec3d(v.head<3>()));
  Mat6d X;
  X.topLeftCorner<3, 3>() = w;
  X.topRightCorner<3, 3>() = mb::skew<double>(Vec3d(v.tail<3>()));
  X.bottomLeftCorner<3, 3>().setZero();
  X.bottomRightCorner<3, 3>() = w;
  return X;
}

// The matrix of x -> x x* f (the force cross product with its arguments swapped).
Mat6d swappedCrossForceMatrix(const Vec6d& f) {
  Mat6d X;
  X.topLeftCorner<3, 3>() = -mb::skew<double>(Vec3d(f.head<3>()));
  X.topRightCorner<3, 3>() = -mb::skew<double>(Vec3d(f.tail<3>()));
  X.bottomLeftCorner<3, 3>() = X.topRightCorner<3, 3>();
  X.bottomRightCorner<3, 3>().setZero();
  return X;
}

Eigen::Matrix<double, 10, 10> roverInputMap(double psi) {
  Eigen::Matrix<double, 10, 10> B = Eigen::Matrix<double, 10, 10>::Identity();
  const double c = std::cos(psi), s = std::sin(psi);
  B(0, 0) = c;
  B(0, 1) = -s;
  B(1, 0) = s;
  B(1, 1) = c;
  return B;
}

}  // namespace

void RoverQlpvSettings::validate() const {
  if (series_order < 1 || series_order > 30) {
    throw Error("rover qLPV settings series_order: expected an integer in [1, 30], got " +
                std::to_string(series_order));
  }
  if (std::isnan(max_scaled_norm) || !(max_scaled_norm > 0.0)) {
    throw Error(
        "rover qLPV settings max_scaled_norm: expected a positive number (infinity "
        "disables scaling), got " +
        formatNumber(max_scaled_norm));
  }
}

RoverQlpvData::RoverQlpvData(const RoverQlpv& qlpv)
    : system(qlpv.system().makeData()),
      A_v(Eigen::Matrix<double, 20, 20>::Zero()),
      B_v(Eigen::Matrix<double, 20, 20>::Zero()),
      d_v(Eigen::Matrix<double, 20, 1>::Zero()),
      C_v(Eigen::Matrix<double, 12, 20>::Zero()),
      D(Eigen::Matrix<double, 12, 20>::Zero()),
      z0(Eigen::Matrix<double, 12, 1>::Zero()),
      coriolis{Eigen::Matrix<double, 10, 10>::Zero(), Eigen::Matrix<double, 10, 10>::Zero()},
      gravity{Eigen::Matrix<double, 10, 1>::Zero(), Eigen::Matrix<double, 10, 1>::Zero()},
      J_dot{Eigen::Matrix<double, 6, 10>::Zero(), Eigen::Matrix<double, 6, 10>::Zero()},
      E(Eigen::Matrix<double, 20, 20>::Identity()),
      Phi1(Eigen::Matrix<double, 20, 20>::Zero()),
      Phi2(Eigen::Matrix<double, 20, 20>::Zero()),
      u_zero(Eigen::Matrix<double, 20, 1>::Zero()) {}

RoverQlpv::RoverQlpv(const RoverSystem& system, const RoverQlpvSettings& settings)
    : QlpvRealisation("rover system qLPV", kNx, kNu, kNz, kNx),
      system_(system),
      settings_((settings.validate(), settings)) {
  for (int i = 0; i < 2; ++i) {
    if (system_.arm(i).tree().nq() != RoverArm::kNq) {
      throw Error("rover qLPV: rover-arm " + system_.arm(i).name() + " has " +
                  std::to_string(system_.arm(i).tree().nq()) + " joints, expected 10");
    }
  }
}

std::unique_ptr<RoverQlpvData> RoverQlpv::makeData() const {
  return std::make_unique<RoverQlpvData>(*this);
}

std::unique_ptr<QlpvData> RoverQlpv::doMakeData() const { return makeData(); }

void RoverQlpv::doScheduling(const VectorCRef& x, const VectorCRef&, VectorRef rho) const {
  rho = x;
}

void RoverQlpv::doDiscretise(const VectorCRef& rho, double dt, QlpvData& data, MatrixRef A,
                             MatrixRef B, VectorRef c, MatrixRef C, MatrixRef D,
                             VectorRef z0) const {
  auto* d = dynamic_cast<RoverQlpvData*>(&data);
  if (d == nullptr) throw Error("rover qLPV: data was not made by RoverQlpv::makeData()");
  discretise(rho, dt, *d, A, B, c, C, D, z0);
}

// Christoffel-consistent Coriolis matrix and gravity of one tree, plus the time derivative of
// its grasp Jacobian, from the world-frame kinematics RoverSystem::forwardDynamics left in the
// tree workspace. With J_k (columns S_j, j supporting body k), Jdot_k (columns v_j x S_j) and the
// world-frame inertia I_k of body k,
//   C = sum_k J_k^T (I_k Jdot_k + B_k J_k),  B_k = 1/2 (crf(v_k) I_k - I_k crm(v_k) + (I_k v_k)x-bar)
// (Echeandia and Wensing 2021), so C qdot = c(q, qdot) - c(q, 0) and dM/dt - 2C is skew. The sums
// over k collapse onto composite (subtree) sums of I_k and B_k: entry (i, j) needs the subtree of
// whichever of i, j is deeper.
void RoverQlpv::treeTerms(int arm_index, RoverQlpvData& data) const {
  constexpr int n = RoverArm::kNq;
  const auto ai = static_cast<std::size_t>(arm_index);
  const RoverArm& arm = system_.arm(arm_index);
  const mb::KinematicTree& tree = arm.tree();
  const std::vector<mb::Body>& bodies = tree.bodies();
  const RoverArmTerms<double>& t = data.system->terms.arm[ai];
  const mb::TreeData<double>& td = t.tree;

  std::array<Mat6d, n> Ic;
  std::array<Mat6d, n> Bc;
  std::array<Vec6d, n> Sd;
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
    const Vec6d& v = td.v_world[k];
    Sd[k] = mb::crossMotion<double>(v, td.S_world[k]);
    if (bodies[k].massless) {
      Ic[k].setZero();
      Bc[k].setZero();
      continue;
    }
    Ic[k] = td.inertia[k].toParent(td.oMi[k]).matrix();
    const Mat6d P = crossForceMatrix(v) * Ic[k];
    // -I crm(v) = (crf(v) I)^T since crm = -crf^T and I is symmetric.
    Bc[k] = 0.5 * (P + P.transpose() + swappedCrossForceMatrix(Vec6d(Ic[k] * v)));
  }
  for (std::size_t k = static_cast<std::size_t>(n); k-- > 0;) {
    const int p = bodies[k].parent;
    if (p >= 0) {
      Ic[static_cast<std::size_t>(p)] += Ic[k];
      Bc[static_cast<std::size_t>(p)] += Bc[k];
    }
  }
  Vec6d up = Vec6d::Zero();  // the world's fictitious upward acceleration
  up.tail<3>() = -tree.gravity();
  Eigen::Matrix<double, 10, 10>& C = data.coriolis[ai];
  Eigen::Matrix<double, 10, 1>& g = data.gravity[ai];
  C.setZero();
  for (int i = 0; i < n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Vec6d& S = td.S_world[si];
    const Vec6d a = Ic[si] * S;
    const Vec6d b = Bc[si].transpose() * S;
    const Vec6d F = Ic[si] * Sd[si] + Bc[si] * S;
    g(i) = a.dot(up);
    for (int j = i; j >= 0; j = bodies[static_cast<std::size_t>(j)].parent) {
      const auto sj = static_cast<std::size_t>(j);
      C(i, j) = a.dot(Sd[sj]) + b.dot(td.S_world[sj]);
      if (j != i) C(j, i) = td.S_world[sj].dot(F);
    }
  }
}

void RoverQlpv::evaluateBlocks(const VectorCRef& rho_state, RoverQlpvData& data) const {
  requireSize("rover qLPV scheduling state rho", rho_state.size(), kNx);
  if (!rho_state.allFinite()) requireFinite("rover qLPV scheduling state rho", rho_state);
  data.u_zero.setZero();
  system_.forwardDynamics(rho_state, data.u_zero, *data.system);
  const RoverSystemTerms<double>& T = data.system->terms;
  const RoverSystemParameters& par = system_.parameters();

  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    treeTerms(i, data);
    // Wheel spin: M_w(psi) = T^T K T (body twist = T(psi) qdot_base) depends on psi = q_2 only,
    // so its Christoffel symbols give
    // C_w(r, c) = 1/2 (dM(r, c) qdot_2 + [c = 2] (dM qdot)_r - [r = 2] (dM qdot)_c).
    const double psi = rho_state(RoverSystem::roverPose(i, 2));
    const Vec3d vb = rho_state.segment<3>(RoverSystem::armRates(i));
    const double c = std::cos(psi), s = std::sin(psi);
    Mat3d Tm = Mat3d::Zero();
    Tm << c, s, 0, -s, c, 0, 0, 0, 1;
    Mat3d Dm = Mat3d::Zero();
    Dm << -s, c, 0, -c, -s, 0, 0, 0, 0;
    const Mat3d& K = system_.arm(i).drive().spinInertiaMatrix();
    const Mat3d dM = Dm.transpose() * K * Tm + Tm.transpose() * K * Dm;
    const Vec3d dMv = dM * vb;
    auto Cw = data.coriolis[si].topLeftCorner<3, 3>();
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) {
        double val = dM(r, col) * vb(2);
        if (col == 2) val += dMv(r);
        if (r == 2) val -= dMv(col);
        Cw(r, col) += 0.5 * val;
      }
    }
    // Time derivative of the grasp Jacobian J = P(p) J_o (J_o: world-origin spatial columns,
    // P(p) moves the linear part to the end-effector point p): Jdot = P(p) Jdot_o + Pdot J_o.
    const RoverArm& arm = system_.arm(i);
    const mb::KinematicTree& tree = arm.tree();
    const mb::TreeData<double>& td = T.arm[si].tree;
    const int ee_body = tree.frames()[static_cast<std::size_t>(arm.endEffectorFrame())].body;
    const Vec3d p = T.arm[si].ee.p;
    const Vec3d vp = T.arm[si].ee_twist.tail<3>();
    Eigen::Matrix<double, 6, 10>& Jd = data.J_dot[si];
    Jd.setZero();
    for (int j = ee_body; j >= 0; j = tree.bodies()[static_cast<std::size_t>(j)].parent) {
      const auto sj = static_cast<std::size_t>(j);
      const Vec6d sd = mb::crossMotion<double>(td.v_world[sj], td.S_world[sj]);
      const Vec3d w_axis = td.S_world[sj].head<3>();
      const Vec3d wd = sd.head<3>();
      Jd.col(j).head<3>() = wd;
      Jd.col(j).tail<3>() = Vec3d(sd.tail<3>()) - p.cross(wd) - vp.cross(w_axis);
    }
  }

  const double wn = par.stabilisation_frequency;
  // Load: gyroscopic term w x I w factored as C_l w with the rigid body's Christoffel-consistent
  // C_l = 1/2 ([w] I - I [w] - [I w]); w is the angular velocity of end-effector L.
  const Vec3d w = T.load_twist.head<3>();
  const Mat3d Iw = T.Mt.topLeftCorner<3, 3>();
  const Mat3d Cl =
      0.5 * (mb::skew<double>(w) * Iw - Iw * mb::skew<double>(w) - mb::skew<double>(Vec3d(Iw * w)));
  const Eigen::Matrix<double, 6, 10>& JL = T.arm[0].J;
  // Load twist = JV qdot_L: angular as grasp L's, CoM velocity = v_L - w x d_L.
  const Vec3d dL = T.arm[0].ee.p - T.load_pose.p;
  Eigen::Matrix<double, 6, 10> JV;
  JV.topRows<3>() = JL.topRows<3>();
  JV.bottomRows<3>() = JL.bottomRows<3>() + mb::skew<double>(dL) * JL.topRows<3>();
  data.load_rhs.setZero();
  data.load_rhs.topLeftCorner<3, 10>() = -Cl * JL.topRows<3>();
  data.load_rhs(5, 10) = -par.load_mass * par.gravity;
  data.load_sol.noalias() = T.Mt_inv * data.load_rhs;

  // Robot equations: columns (u_i, qdot_i, constant) of G_i qddot_i = B_i u_i - C_i qdot_i - g_i
  // (before the contact wrenches).
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    data.arm_rhs[si].leftCols<10>() = roverInputMap(rho_state(RoverSystem::roverPose(i, 2)));
    data.arm_rhs[si].middleCols<10>(10) = -data.coriolis[si];
    data.arm_rhs[si].col(20) = -data.gravity[si];
    data.arm_sol[si] = T.G_llt[si].solve(data.arm_rhs[si]);
  }

  // Schur complement right-hand sides, one column per u, qdot entry and the constant:
  // rhs_i = J_i a0_i - GammaT_i a0_load - b_i with the loop-closure terms
  // b_i = -Jdot_i qdot_i + GammaTdot_i V - 2 wn (J_i qdot_i - GammaT_i V) - wn^2 e_i, V = JV qdot_L.
  data.kkt_rhs.setZero();
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Eigen::Matrix<double, 6, 10>& J = T.arm[si].J;
    const Mat6d& G = T.GammaT[si];
    const mb::Transform<double>& grasp = i == 0 ? par.grasp_L : par.grasp_R;
    const Vec3d d = T.load_pose.R * grasp.p;  // from the CoM to grasp i
    const Vec3d d_rate = w.cross(d);
    auto rows = data.kkt_rhs.middleRows<6>(6 * i);
    rows.middleCols<10>(RoverSystem::armCoordinates(i)).noalias() =
        J * data.arm_sol[si].leftCols<10>();
    auto vi = rows.middleCols<10>(RoverSystem::armRates(i));
    vi.noalias() = J * data.arm_sol[si].middleCols<10>(10);
    vi += data.J_dot[si] + (2.0 * wn) * J;
    auto vL = rows.middleCols<10>(20);
    vL.noalias() -= G * data.load_sol.leftCols<10>();
    vL.noalias() -= (2.0 * wn) * (G * JV);
    vL.bottomRows<3>().noalias() += mb::skew<double>(d_rate) * JL.topRows<3>();
    rows.col(40).noalias() = J * data.arm_sol[si].col(20);
    rows.col(40).noalias() -= G * data.load_sol.col(10);
    rows.col(40) += (wn * wn) * T.position_error[si];
  }
  data.kkt_Q = T.schur_llt.solve(data.kkt_rhs);

  data.B_v.setZero();
  data.A_v.setZero();
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const auto Qi = data.kkt_Q.middleRows<6>(6 * i);
    auto Bi = data.B_v.middleRows<10>(RoverSystem::armCoordinates(i));
    Bi.middleCols<10>(RoverSystem::armInputs(i)) = data.arm_sol[si].leftCols<10>();
    Bi.noalias() -= T.Ginv_Jt[si] * Qi.leftCols<20>();
    auto Ai = data.A_v.middleRows<10>(RoverSystem::armCoordinates(i));
    Ai.middleCols<10>(RoverSystem::armCoordinates(i)) = data.arm_sol[si].middleCols<10>(10);
    Ai.noalias() -= T.Ginv_Jt[si] * Qi.middleCols<20>(20);
    data.d_v.segment<10>(RoverSystem::armCoordinates(i)) = data.arm_sol[si].col(20);
    data.d_v.segment<10>(RoverSystem::armCoordinates(i)).noalias() -= T.Ginv_Jt[si] * Qi.col(40);
  }
  data.D = data.kkt_Q.leftCols<20>();
  data.C_v = data.kkt_Q.middleCols<20>(20);
  data.z0 = data.kkt_Q.col(40);
}

void RoverQlpv::evaluate(const VectorCRef& rho_state, RoverQlpvData& data, MatrixRef A, MatrixRef B,
                         VectorRef d, MatrixRef C, MatrixRef D, VectorRef z0) const {
  requireShapeOf("rover qLPV output A", A.rows(), A.cols(), kNx, kNx);
  requireShapeOf("rover qLPV output B", B.rows(), B.cols(), kNx, kNu);
  requireSize("rover qLPV output d", d.size(), kNx);
  requireShapeOf("rover qLPV output C", C.rows(), C.cols(), kNz, kNx);
  requireShapeOf("rover qLPV output D", D.rows(), D.cols(), kNz, kNu);
  requireSize("rover qLPV output z0", z0.size(), kNz);
  evaluateBlocks(rho_state, data);
  A.setZero();
  A.topRightCorner<kNq, kNq>().setIdentity();
  A.bottomRightCorner<kNq, kNq>() = data.A_v;
  B.topRows<kNq>().setZero();
  B.bottomRows<kNq>() = data.B_v;
  d.head<kNq>().setZero();
  d.tail<kNq>() = data.d_v;
  C.leftCols<kNq>().setZero();
  C.rightCols<kNq>() = data.C_v;
  D = data.D;
  z0 = data.z0;
}

void RoverQlpv::discretiseBlocks(double dt, RoverQlpvData& data) const {
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    throw Error("rover qLPV discretise dt: expected a positive finite sample time, got " +
                formatNumber(dt));
  }
  using Mat20 = Eigen::Matrix<double, 20, 20>;
  const double norm = (data.A_v * dt).cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  while (s < 60 && norm > settings_.max_scaled_norm * std::ldexp(1.0, s)) ++s;
  double h = std::ldexp(dt, -s);
  data.squarings = s;
  data.X = data.A_v * h;
  const int p = settings_.series_order;
  // 1/k! for k <= p.
  std::array<double, 34> inv_fact{};
  inv_fact[0] = 1.0;
  for (int k = 1; k <= p; ++k)
    inv_fact[static_cast<std::size_t>(k)] = inv_fact[static_cast<std::size_t>(k - 1)] / k;
  // phi2(X) = sum_{j <= p-2} X^j / (j+2)!, then phi1 = I + X phi2 and exp = I + X phi1: each
  // truncated so that exp carries X^p and all three are exact to O(h^(p+1)). phi2 is evaluated by
  // Paterson-Stockmeyer: powers X..X^b, then Horner in X^b over blocks of b terms, which takes
  // about 2 sqrt(p) matrix products instead of p - 2.
  const int m = p - 2;  // degree of phi2
  if (m < 0) {
    data.P.setZero();
  } else {
    int b = 1;
    while (b * b < m + 1) ++b;
    b = std::min(b, static_cast<int>(data.powers.size()) - 1);
    data.powers[1] = data.X;
    for (int k = 2; k <= b; ++k)
      data.powers[static_cast<std::size_t>(k)].noalias() =
          data.powers[static_cast<std::size_t>(k - 1)] * data.X;
    const auto coeff = [&](int j) { return inv_fact[static_cast<std::size_t>(j + 2)]; };
    // Block r: sum_{i < b, rb + i <= m} c_{rb+i} X^i.
    const auto block = [&](int r, Mat20& out) {
      out = Mat20::Identity() * coeff(r * b);
      for (int i = 1; i < b && r * b + i <= m; ++i) {
        out += coeff(r * b + i) * data.powers[static_cast<std::size_t>(i)];
      }
    };
    const int R = m / b;
    block(R, data.P);
    for (int r = R - 1; r >= 0; --r) {
      data.T.noalias() = data.powers[static_cast<std::size_t>(b)] * data.P;
      block(r, data.P);
      data.P += data.T;
    }
  }
  data.Phi2 = (h * h) * data.P;
  data.T.noalias() = data.X * data.P;
  data.T.diagonal().array() += 1.0;  // phi1
  data.Phi1 = h * data.T;
  data.E.noalias() = data.X * data.T;
  data.E.diagonal().array() += 1.0;
  // Doubling: E(2h) = E^2, Phi1(2h) = (I + E) Phi1, Phi2(2h) = (I + E) Phi2 + h Phi1.
  for (int r = 0; r < s; ++r) {
    data.T.noalias() = data.E * data.Phi2;
    data.Phi2 += data.T + h * data.Phi1;
    data.T.noalias() = data.E * data.Phi1;
    data.Phi1 += data.T;
    data.T.noalias() = data.E * data.E;
    data.E = data.T;
    h *= 2.0;
  }
}

void RoverQlpv::discretise(const VectorCRef& rho_state, double dt, RoverQlpvData& data,
                           MatrixRef Ad, MatrixRef Bd, VectorRef dd, MatrixRef Cd, MatrixRef Dd,
                           VectorRef zd) const {
  requireShapeOf("rover qLPV output Ad", Ad.rows(), Ad.cols(), kNx, kNx);
  requireShapeOf("rover qLPV output Bd", Bd.rows(), Bd.cols(), kNx, kNu);
  requireSize("rover qLPV output dd", dd.size(), kNx);
  requireShapeOf("rover qLPV output Cd", Cd.rows(), Cd.cols(), kNz, kNx);
  requireShapeOf("rover qLPV output Dd", Dd.rows(), Dd.cols(), kNz, kNu);
  requireSize("rover qLPV output zd", zd.size(), kNz);
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    throw Error("rover qLPV discretise dt: expected a positive finite sample time, got " +
                formatNumber(dt));
  }
  evaluateBlocks(rho_state, data);
  discretiseBlocks(dt, data);
  Ad.setZero();
  Ad.topLeftCorner<kNq, kNq>().setIdentity();
  Ad.topRightCorner<kNq, kNq>() = data.Phi1;
  Ad.bottomRightCorner<kNq, kNq>() = data.E;
  Bd.topRows<kNq>().noalias() = data.Phi2 * data.B_v;
  Bd.bottomRows<kNq>().noalias() = data.Phi1 * data.B_v;
  dd.head<kNq>().noalias() = data.Phi2 * data.d_v;
  dd.tail<kNq>().noalias() = data.Phi1 * data.d_v;
  Cd.leftCols<kNq>().setZero();
  Cd.rightCols<kNq>() = data.C_v;
  Dd = data.D;
  zd = data.z0;
}

}  // namespace octane::experiments
