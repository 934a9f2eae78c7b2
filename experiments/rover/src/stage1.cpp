#include "octane/experiments/rover/stage1.hpp"

#include <cmath>
#include <sstream>

#include "octane/core/error.hpp"

namespace octane::experiments {

using namespace octane::formulations;  // stage-1 and allocation helpers

mb::Transform<double> roverGrasp(const RoverSystem& model, int arm) {
  const auto& g = arm == 0 ? model.parameters().grasp_L : model.parameters().grasp_R;
  return g;
}

namespace {}  // namespace

void RoverStage1Settings::validate() const {
  impedance.validate();
  ik.validate(10);
}

RoverStage1::RoverStage1(const RoverSystem& model, const LoadReference& reference,
                         RoverStage1Settings settings)
    : model_(&model),
      reference_(&reference),
      settings_((settings.validate(), std::move(settings))),
      grasp_{roverGrasp(model, 0), roverGrasp(model, 1)},
      impedance_(settings_.impedance),
      ik_{WeightedPseudoInverseIk(10, settings_.ik), WeightedPseudoInverseIk(10, settings_.ik)} {}

void RoverStage1::compute(double t, const VectorCRef& y, const RoverSystemData& d,
                          RoverStage1Output& out) {
  requireSize("RoverStage1::compute y", y.size(), RoverSystem::kNx);
  reference_->evaluate(t, load_);
  for (int i = 0; i < 2; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const auto& a = d.terms.arm[si];
    attachedMotion(load_, grasp_[si], out.desired[si]);
    const mb::Transform<double>& actual = a.ee;
    const Vector6 velocity = a.ee_twist;
    ImpedanceLaw::poseError(out.desired[si].pose, actual, out.pose_error[si]);
    impedance_.commandedAcceleration(out.desired[si], actual, velocity, out.commanded[si]);
    const Vector6 jdot_qdot = a.Jdot_qdot;
    ik_[si].accelerations(a.J, jdot_qdot, out.commanded[si],
                          y.segment<10>(RoverSystem::roverVelocity(i, 0)),
                          out.qdd.segment<10>(RoverSystem::roverPose(i, 0)));
    out.damping[si] = ik_[si].damping();
    out.sigma_min[si] = ik_[si].smallestSingularValue();
  }
}

void RoverReferenceSettings::validate() const {
  load.validate();
  WeightedIkSettings ik;
  ik.W = W;
  ik.validate(10);
  if (!(step > 0.0) || !std::isfinite(step)) {
    std::ostringstream os;
    os << "RoverReferenceSettings.step: expected a finite value > 0, got " << step;
    throw Error(os.str());
  }
  if (!(clik_gain >= 0.0) || !std::isfinite(clik_gain)) {
    std::ostringstream os;
    os << "RoverReferenceSettings.clik_gain: expected a finite value >= 0, got " << clik_gain;
    throw Error(os.str());
  }
}

RoverReference::RoverReference(const RoverSystem& model, RoverReferenceSettings settings)
    : settings_((settings.validate(), std::move(settings))), load_(settings_.load) {
  const double T = load_.duration();
  const int steps = std::max(1, static_cast<int>(std::ceil(T / settings_.step - 1e-9)));
  step_ = T / steps;
  q_.resize(20, steps + 1);
  qdot_.resize(20, steps + 1);

  WeightedIkSettings ik_settings;
  ik_settings.W = settings_.W;
  std::array<WeightedPseudoInverseIk, 2> ik{WeightedPseudoInverseIk(10, ik_settings),
                                            WeightedPseudoInverseIk(10, ik_settings)};
  const std::array<mb::Transform<double>, 2> grasp{roverGrasp(model, 0), roverGrasp(model, 1)};
  // The IK needs each arm's end-effector pose and Jacobian only: forward kinematics of the two
  // trees, not the system's dynamics terms (the same poses and Jacobians, a fraction of the work).
  using models::multibody::TreeData;
  std::array<TreeData<double>, 2> trees{TreeData<double>(model.arm(0).tree()),
                                        TreeData<double>(model.arm(1).tree())};
  Eigen::Matrix<double, 6, 10> J;
  RigidMotion load, desired;
  // Velocity-level IK with pose feedback (closed-loop IK): qdot_i = J_W^+ (V_di + k e_i).
  auto rates = [&](double t, const Eigen::Matrix<double, 20, 1>& q,
                   Eigen::Matrix<double, 20, 1>& qdot, double& error) {
    load_.evaluate(t, load);
    error = 0.0;
    for (int i = 0; i < 2; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const RoverArm& arm = model.arm(i);
      const int ee = arm.endEffectorFrame();
      models::multibody::forwardKinematics<double>(arm.tree(), trees[si],
                                                   q.segment<10>(RoverSystem::roverPose(i, 0)));
      models::multibody::frameJacobian<double>(arm.tree(), trees[si], ee, J);
      attachedMotion(load, grasp[si], desired);
      Vector6 e;
      ImpedanceLaw::poseError(desired.pose, mb::framePose<double>(arm.tree(), trees[si], ee), e);
      error = std::max(error, e.cwiseAbs().maxCoeff());
      const Vector6 xdot = desired.velocity + settings_.clik_gain * e;
      ik[si].velocities(J, xdot, qdot.segment<10>(RoverSystem::roverPose(i, 0)));
      if (ik[si].damping() > 0.0) {
        std::ostringstream os;
        os << "RoverReference: the IK of arm " << (i == 0 ? "L" : "R") << " is near a singularity"
           << " at t = " << t << " s (sigma_min " << ik[si].smallestSingularValue()
           << "): the load reference leaves the arms' well-conditioned workspace";
        throw Error(os.str());
      }
    }
  };

  Eigen::Matrix<double, 20, 1> q = model.nominalState().head<20>();
  Eigen::Matrix<double, 20, 1> k1, k2, k3, k4, tmp;
  double err = 0.0, unused = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const double t = k * step_;
    rates(t, q, k1, err);
    worst_error_ = std::max(worst_error_, err);
    q_.col(k) = q;
    qdot_.col(k) = k1;
    if (k == steps) break;
    tmp = q + 0.5 * step_ * k1;
    rates(t + 0.5 * step_, tmp, k2, unused);
    tmp = q + 0.5 * step_ * k2;
    rates(t + 0.5 * step_, tmp, k3, unused);
    tmp = q + step_ * k3;
    rates(t + step_, tmp, k4, unused);
    q += (step_ / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

void RoverReference::evaluate(double t, VectorRef x_ref, VectorRef u_ref) const {
  requireSize("RoverReference::evaluate x_ref", x_ref.size(), 40);
  requireSize("RoverReference::evaluate u_ref", u_ref.size(), 20);
  if (!std::isfinite(t)) {
    std::ostringstream os;
    os << "RoverReference::evaluate t: expected a finite time, got " << t;
    throw Error(os.str());
  }
  u_ref.setZero();
  const Eigen::Index last = q_.cols() - 1;
  if (t <= 0.0) {
    x_ref.head<20>() = q_.col(0);
    x_ref.tail<20>().setZero();
    return;
  }
  if (t >= last * step_) {
    x_ref.head<20>() = q_.col(last);
    x_ref.tail<20>().setZero();
    return;
  }
  const auto k = std::min<Eigen::Index>(static_cast<Eigen::Index>(t / step_), last - 1);
  const double s = t / step_ - static_cast<double>(k);
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  x_ref.head<20>() = h00 * q_.col(k) + (h10 * step_) * qdot_.col(k) + h01 * q_.col(k + 1) +
                     (h11 * step_) * qdot_.col(k + 1);
  x_ref.tail<20>() = (d00 / step_) * q_.col(k) + d10 * qdot_.col(k) +
                     (d01 / step_) * q_.col(k + 1) + d11 * qdot_.col(k + 1);
}

}  // namespace octane::experiments
