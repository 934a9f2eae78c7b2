#include "octane/experiments/rover/system.hpp"

#include "system_impl.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <numbers>
#include <string>

#include "octane/core/error.hpp"

namespace octane::experiments {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix<double, 10, 10> matrixB(double psi) {
  Eigen::Matrix<double, 10, 10> B = Eigen::Matrix<double, 10, 10>::Identity();
  B(0, 0) = std::cos(psi);
  B(0, 1) = -std::sin(psi);
  B(1, 0) = std::sin(psi);
  B(1, 1) = std::cos(psi);
  return B;
}

}  // namespace

RoverSystemData::RoverSystemData(const RoverSystem& system)
    : DynamicsData(RoverSystem::kNx, RoverSystem::kNu, 0),
      terms({&system.arm(0), &system.arm(1)}),
      ad({&system.arm(0), &system.arm(1)}),
      y_ad(Eigen::Matrix<RoverAutoDiff, 40, 1>::Zero()),
      u_buf(Eigen::Matrix<double, 20, 1>::Zero()),
      dQ_du(Eigen::Matrix<double, 12, 20>::Zero()),
      dQ_dy(Eigen::Matrix<double, 12, 40>::Zero()),
      tree_ad({&system.arm(0), &system.arm(1)}) {
  for (std::size_t i = 0; i < 2; ++i) {
    q_ad[i].setZero();
    v_ad[i].setZero();
    qdd_ad[i].setZero();
    dres_q[i].setZero();
    Ginv_dres_q[i].setZero();
  }
  dres_load.setZero();
  dres_loop.setZero();
  dQ_local.setZero();
  dqdd_local.setZero();
}

RoverSystem::RoverSystem(const RoverSystemParameters& parameters)
    : ContinuousDynamics("rover system", kNx, kNu, 0),
      params_((parameters.validate(), parameters)),
      arm_L_(params_, "L"),
      arm_R_(params_, "R") {
  load_I_com_ = mb::boxInertia(params_.load_mass, params_.load_box);
  load_inertia_ =
      mb::Inertia<double>::fromCom(params_.load_mass, Eigen::Vector3d::Zero(), load_I_com_);
  std::vector<std::string> xs, us;
  for (const char* side : {"L", "R"}) {
    const std::string s(side);
    xs.push_back("rover " + s + " x");
    xs.push_back("rover " + s + " y");
    xs.push_back("rover " + s + " psi");
    for (int k = 1; k <= 7; ++k) xs.push_back("arm " + s + " joint " + std::to_string(k));
  }
  const std::size_t nq = xs.size();
  for (std::size_t k = 0; k < nq; ++k) xs.push_back(xs[k] + " rate");
  for (const char* side : {"L", "R"}) {
    const std::string s(side);
    us.push_back("rover " + s + " force x");
    us.push_back("rover " + s + " force y");
    us.push_back("rover " + s + " moment z");
    for (int k = 1; k <= 7; ++k)
      us.push_back("arm " + s + " joint " + std::to_string(k) + " torque");
  }
  setNames(xs, us);
  solveNominal();
}

RoverSystemData& RoverSystem::cast(DynamicsData& d) {
  auto* rd = dynamic_cast<RoverSystemData*>(&d);
  if (rd == nullptr)
    throw Error("rover system: workspace was not made by RoverSystem::makeWorkspace");
  return *rd;
}

std::unique_ptr<RoverSystemData> RoverSystem::makeData() const {
  return std::make_unique<RoverSystemData>(*this);
}

std::unique_ptr<DynamicsData> RoverSystem::doMakeWorkspace() const { return makeData(); }

void RoverSystem::solveNominal() {
  nominal_ = Vector::Zero(kNx);
  mb::Transform<double> load;
  load.p = params_.load_position;
  for (int i = 0; i < 2; ++i) {
    const RoverArm& a = arm(i);
    const Eigen::Vector3d& pose = i == 0 ? params_.rover_L_pose : params_.rover_R_pose;
    const mb::Transform<double> target = load * (i == 0 ? params_.grasp_L : params_.grasp_R);
    Eigen::Matrix<double, 10, 1> q;
    q << pose.x(), pose.y(), pose.z() * kDeg, 0, 0, 0, 0, 0, 0, 0;
    for (int k = 0; k < 7; ++k) q(3 + k) = params_.theta0_deg[static_cast<std::size_t>(k)] * kDeg;
    mb::TreeData<double> td(a.tree());
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 10);
    double err = 1.0;
    for (int it = 0; it < 100 && err > 1e-12; ++it) {
      mb::forwardKinematics<double>(a.tree(), td, q);
      const mb::Transform<double> X = mb::framePose<double>(a.tree(), td, a.endEffectorFrame());
      mb::Vec6<double> e;
      e.head<3>() = mb::rotationLog<double>(mb::Mat3<double>(target.R * X.R.transpose()));
      e.tail<3>() = target.p - X.p;
      err = e.norm();
      if (err <= 1e-12) break;
      mb::frameJacobian<double>(a.tree(), td, a.endEffectorFrame(), J);
      const Eigen::Matrix<double, 6, 7> Ja = J.rightCols<7>();
      q.tail<7>() += Ja.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(e);
    }
    if (!(err <= 1e-12)) {
      throw Error("rover system: grasp IK of arm " + a.name() + " did not converge from theta0 (" +
                  "pose error " + formatNumber(err) +
                  "): the grasp is unreachable or singular for these parameters");
    }
    nominal_.segment<10>(armCoordinates(i)) = q;
  }
}

void RoverSystem::computeTerms(const VectorCRef& y, RoverSystemData& d) const {
  requireSize("rover system state y", y.size(), kNx);
  requireFinite("rover system state y", y);
  evaluateTerms<double>(y, d.terms);
  d.terms_state = y;
  d.terms_valid = true;
}

void RoverSystem::forwardDynamics(const VectorCRef& y, const VectorCRef& u,
                                  RoverSystemData& d) const {
  requireSize("rover system state y", y.size(), kNx);
  requireSize("rover system input u", u.size(), kNu);
  if (!y.allFinite()) requireFinite("rover system state y", y);
  if (!u.allFinite()) requireFinite("rover system input u", u);
  evaluate<double>(y, u, d.terms);
  d.terms_state = y;
  d.terms_valid = true;
}

void RoverSystem::doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef&,
                         DynamicsData& data) const {
  RoverSystemData& d = cast(data);
  evaluate<double>(x, u, d.terms);
  d.terms_state = x;
  d.terms_valid = true;
  d.f.head<kNq>() = x.tail<kNq>();
  d.f.tail<kNq>() = d.terms.qdd;
}

void RoverSystem::doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                             DynamicsData& data) const {
  RoverSystemData& d = cast(data);
  doCalc(x, u, p, data);
  stateDerivatives(x, u, d);
  inputDerivatives(x, d);
}

void RoverSystem::calcDiffByAutodiff(const VectorCRef& x, const VectorCRef& u,
                                     RoverSystemData& d) const {
  requireSize("rover system state y", x.size(), kNx);
  requireSize("rover system input u", u.size(), kNu);
  requireFinite("rover system state y", x);
  requireFinite("rover system input u", u);
  doCalc(x, u, Vector(), d);
  // Derivatives with respect to y by forward-mode autodiff of the whole evaluation.
  for (int k = 0; k < kNx; ++k) {
    d.y_ad(k).value() = x(k);
    d.y_ad(k).derivatives().setZero();
    d.y_ad(k).derivatives()(k) = 1.0;
  }
  evaluate<RoverAutoDiff>(d.y_ad, u, d.ad);
  d.fx.setZero();
  d.fx.topRightCorner<kNq, kNq>().setIdentity();
  for (int k = 0; k < kNq; ++k) d.fx.row(kNq + k) = d.ad.qdd(k).derivatives().transpose();
  for (int k = 0; k < 12; ++k) d.dQ_dy.row(k) = d.ad.Q(k).derivatives().transpose();
  inputDerivatives(x, d);
}

void RoverSystem::inputDerivatives(const VectorCRef& x, RoverSystemData& d) const {
  // The dynamics are affine in u: d(Q, qdd)/du follows from the same factorisations.
  const RoverSystemTerms<double>& t = d.terms;
  d.fu.setZero();
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Eigen::Matrix<double, 10, 10> Y = t.G_llt[si].solve(matrixB(x(roverPose(i, 2))));
    Eigen::Matrix<double, 12, 10> rhs = Eigen::Matrix<double, 12, 10>::Zero();
    rhs.middleRows<6>(6 * i) = t.arm[si].J * Y;
    const Eigen::Matrix<double, 12, 10> dQ = t.schur_llt.solve(rhs);
    d.dQ_du.middleCols<10>(armInputs(i)) = dQ;
    for (int j = 0; j < 2; ++j) {
      const auto sj = static_cast<std::size_t>(j);
      auto block = d.fu.block<10, 10>(armRates(j), armInputs(i));
      block.noalias() = -t.Ginv_Jt[sj] * dQ.middleRows<6>(6 * j);
      if (i == j) block += Y;
    }
  }
}

void RoverSystem::inverseDynamics(const VectorCRef& y, const VectorCRef& qdd, const VectorCRef& Q,
                                  RoverSystemData& d, VectorRef u) const {
  requireSize("rover system inverseDynamics qdd", qdd.size(), kNq);
  requireSize("rover system inverseDynamics Q", Q.size(), 12);
  requireSize("rover system inverseDynamics output u", u.size(), kNu);
  requireFinite("rover system inverseDynamics qdd", qdd);
  requireFinite("rover system inverseDynamics Q", Q);
  computeTerms(y, d);
  for (int i = 0; i < 2; ++i) {
    const RoverArmTerms<double>& a = d.terms.arm[static_cast<std::size_t>(i)];
    Eigen::Matrix<double, 10, 1> gen = a.G * qdd.segment<10>(armCoordinates(i)) + a.c;
    gen.noalias() += a.J.transpose() * Q.segment<6>(6 * i);
    const double psi = y(roverPose(i, 2));
    const double c = std::cos(psi), s = std::sin(psi);
    auto ui = u.segment<10>(armInputs(i));
    ui(0) = c * gen(0) + s * gen(1);
    ui(1) = -s * gen(0) + c * gen(1);
    ui.tail<8>() = gen.tail<8>();
  }
}

void RoverSystem::loadWrench(const VectorCRef& y, const VectorCRef& qdd, RoverSystemData& d,
                             VectorRef wrench) const {
  requireSize("rover system loadWrench qdd", qdd.size(), kNq);
  requireSize("rover system loadWrench output", wrench.size(), 6);
  requireFinite("rover system loadWrench qdd", qdd);
  computeTerms(y, d);
  const Eigen::Matrix<double, 10, 1> qdd_L = qdd.head<10>();
  const mb::Vec6<double> acc = rover_detail::loadAccelerationFromGrasp<double>(d.terms, qdd_L);
  wrench = d.terms.Mt * acc + d.terms.bt;
}

void RoverSystem::constraintResiduals(const VectorCRef& y, const VectorCRef& qdd,
                                      RoverSystemData& d, VectorRef position, VectorRef velocity,
                                      VectorRef acceleration) const {
  requireSize("rover system constraintResiduals qdd", qdd.size(), kNq);
  requireSize("rover system constraintResiduals position", position.size(), 6);
  requireSize("rover system constraintResiduals velocity", velocity.size(), 6);
  requireSize("rover system constraintResiduals acceleration", acceleration.size(), 6);
  computeTerms(y, d);
  const RoverSystemTerms<double>& t = d.terms;
  position = t.position_error[1];
  velocity = t.velocity_error[1];
  const Eigen::Matrix<double, 10, 1> qdd_L = qdd.head<10>();
  const mb::Vec6<double> dV = rover_detail::loadAccelerationFromGrasp<double>(t, qdd_L);
  acceleration = t.arm[1].J * qdd.segment<10>(10) + t.arm[1].Jdot_qdot - t.GammaT[1] * dV -
                 t.GammaT_dot_twist[1];
}

double RoverSystem::kineticEnergy(const VectorCRef& y, RoverSystemData& d) const {
  computeTerms(y, d);
  double T = 0.5 * d.terms.load_twist.dot(d.terms.Mt * d.terms.load_twist);
  for (int i = 0; i < 2; ++i) {
    const auto v = y.segment<10>(armRates(i));
    T += 0.5 * v.dot(d.terms.arm[static_cast<std::size_t>(i)].G * v);
  }
  return T;
}

double RoverSystem::potentialEnergy(const VectorCRef& y, RoverSystemData& d) const {
  computeTerms(y, d);
  double mz = params_.load_mass * d.terms.load_pose.p.z();
  for (int i = 0; i < 2; ++i) {
    const RoverArm& a = arm(i);
    const mb::TreeData<double>& td = d.terms.arm[static_cast<std::size_t>(i)].tree;
    for (std::size_t b = 0; b < a.tree().bodies().size(); ++b) {
      const mb::Inertia<double>& in = a.tree().bodies()[b].inertia;
      mz += (td.oMi[b].R * in.h).z() + in.m * td.oMi[b].p.z();
    }
  }
  return params_.gravity * mz;
}

void RoverSystem::wheelRates(const VectorCRef& y, VectorRef rates) const {
  requireSize("rover system state y", y.size(), kNx);
  requireSize("rover system wheel rates output", rates.size(), 8);
  for (int i = 0; i < 2; ++i) {
    const double psi = y(roverPose(i, 2));
    const double c = std::cos(psi), s = std::sin(psi);
    const double xd = y(roverVelocity(i, 0)), yd = y(roverVelocity(i, 1));
    const Eigen::Vector3d nu(c * xd + s * yd, -s * xd + c * yd, y(roverVelocity(i, 2)));
    arm(i).drive().wheelRates(nu, rates.segment<4>(4 * i));
  }
}

void RoverSystem::wheelTorques(const VectorCRef& u, VectorRef torques) const {
  requireSize("rover system input u", u.size(), kNu);
  requireSize("rover system wheel torques output", torques.size(), 8);
  for (int i = 0; i < 2; ++i) {
    arm(i).drive().wheelTorques(u.segment<3>(armInputs(i)), torques.segment<4>(4 * i));
  }
}

template void RoverSystem::evaluateTerms<double>(
    const Eigen::Ref<const Eigen::Matrix<double, 40, 1>>&, RoverSystemTerms<double>&) const;
template void RoverSystem::evaluate<double>(const Eigen::Ref<const Eigen::Matrix<double, 40, 1>>&,
                                            const Eigen::Ref<const Eigen::Matrix<double, 20, 1>>&,
                                            RoverSystemTerms<double>&) const;

}  // namespace octane::experiments
