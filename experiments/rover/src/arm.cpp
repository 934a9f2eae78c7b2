#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "octane/experiments/rover/system.hpp"

namespace octane::experiments {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<mb::MecanumWheel> paperWheels(const RoverSystemParameters& p) {
  // Eq 7: e_b1 = e_b4 = (cos b, -sin b), e_b2 = e_b3 = (cos b, sin b).
  const double beta = p.roller_angle_deg * kDeg;
  return {mb::MecanumWheel{Eigen::Vector2d(p.wheel_a, p.wheel_b), -beta},
          mb::MecanumWheel{Eigen::Vector2d(p.wheel_a, -p.wheel_b), beta},
          mb::MecanumWheel{Eigen::Vector2d(-p.wheel_a, p.wheel_b), beta},
          mb::MecanumWheel{Eigen::Vector2d(-p.wheel_a, -p.wheel_b), -beta}};
}

}  // namespace

RoverArm::RoverArm(const RoverSystemParameters& p, const std::string& name)
    : name_(name),
      tree_(Eigen::Vector3d(0.0, 0.0, -p.gravity)),
      drive_(paperWheels(p), p.wheel_radius, p.wheel_spin_inertia) {
  const mb::Inertia<double> rover =
      mb::Inertia<double>::fromCom(p.rover_mass, Eigen::Vector3d(0.0, 0.0, p.rover_com_height),
                                   mb::boxInertia(p.rover_mass, p.rover_box));
  const mb::PlanarBase base = mb::addPlanarBase(tree_, rover, name + " rover ");
  mb::Transform<double> frame0;
  frame0.p = Eigen::Vector3d(0.0, 0.0, p.arm_base_height);
  const mb::DhChain chain =
      mb::addDhChain(tree_, base.yaw, frame0, std::vector<mb::DhRow>(p.dh.begin(), p.dh.end()),
                     std::vector<mb::LinkBox>(p.links.begin(), p.links.end()), name + " arm ");
  ee_frame_ = chain.end_frame;
}

template <typename S>
void wheelSpinTerms(const Eigen::Matrix3d& K, const S& psi, const mb::Vec3<S>& qd,
                    Eigen::Matrix<S, 3, 3>& M_w, mb::Vec3<S>& c_w) {
  using std::cos;
  using std::sin;
  const S c = cos(psi);
  const S s = sin(psi);
  mb::Mat3<S> T = mb::Mat3<S>::Zero();  // body twist = T qdot_base
  T(0, 0) = c;
  T(0, 1) = s;
  T(1, 0) = -s;
  T(1, 1) = c;
  T(2, 2) = S(1);
  mb::Mat3<S> D = mb::Mat3<S>::Zero();  // dT/dpsi
  D(0, 0) = -s;
  D(0, 1) = c;
  D(1, 0) = -c;
  D(1, 1) = -s;
  const mb::Mat3<S> Ks = K.cast<S>();
  M_w.noalias() = T.transpose() * Ks * T;
  const mb::Mat3<S> dM = D.transpose() * Ks * T + T.transpose() * Ks * D;  // dM_w/dpsi
  const mb::Vec3<S> dMqd = dM * qd;
  c_w = qd(2) * dMqd;
  c_w(2) -= S(0.5) * qd.dot(dMqd);
}

template <typename S>
void computeRoverArmTerms(const RoverArm& arm, RoverArmTerms<S>& t,
                          const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& q,
                          const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& v) {
  const mb::KinematicTree& tree = arm.tree();
  const int ee = arm.endEffectorFrame();
  mb::computeAllTerms<S>(tree, t.tree, q, v);
  t.G = t.tree.M;
  t.c = t.tree.tau;
  mb::frameJacobian<S>(tree, t.tree, ee, t.J);
  t.Jdot_qdot = mb::frameJdotQdot<S>(tree, t.tree, ee);
  t.ee = mb::framePose<S>(tree, t.tree, ee);
  t.ee_twist = mb::frameVelocity<S>(tree, t.tree, ee);
  mb::Mat3<S> M_w;
  mb::Vec3<S> c_w;
  wheelSpinTerms<S>(arm.drive().spinInertiaMatrix(), q(2), mb::Vec3<S>(v.template head<3>()), M_w,
                    c_w);
  t.G.template topLeftCorner<3, 3>() += M_w;
  t.c.template head<3>() += c_w;
}

template void wheelSpinTerms<double>(const Eigen::Matrix3d&, const double&, const mb::Vec3<double>&,
                                     Eigen::Matrix<double, 3, 3>&, mb::Vec3<double>&);
template void wheelSpinTerms<RoverAutoDiff>(const Eigen::Matrix3d&, const RoverAutoDiff&,
                                            const mb::Vec3<RoverAutoDiff>&,
                                            Eigen::Matrix<RoverAutoDiff, 3, 3>&,
                                            mb::Vec3<RoverAutoDiff>&);
template void computeRoverArmTerms<double>(const RoverArm&, RoverArmTerms<double>&,
                                           const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>&,
                                           const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>&);
template void computeRoverArmTerms<RoverAutoDiff>(
    const RoverArm&, RoverArmTerms<RoverAutoDiff>&,
    const Eigen::Ref<const Eigen::Matrix<RoverAutoDiff, 10, 1>>&,
    const Eigen::Ref<const Eigen::Matrix<RoverAutoDiff, 10, 1>>&);

}  // namespace octane::experiments
