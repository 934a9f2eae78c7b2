#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "octane/models/multibody/rover_system.hpp"

namespace octane::models::multibody {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<MecanumWheel> paperWheels(const RoverSystemParameters& p) {
  // Eq 7: e_b1 = e_b4 = (cos b, -sin b), e_b2 = e_b3 = (cos b, sin b).
  const double beta = p.roller_angle_deg * kDeg;
  return {MecanumWheel{Eigen::Vector2d(p.wheel_a, p.wheel_b), -beta},
          MecanumWheel{Eigen::Vector2d(p.wheel_a, -p.wheel_b), beta},
          MecanumWheel{Eigen::Vector2d(-p.wheel_a, p.wheel_b), beta},
          MecanumWheel{Eigen::Vector2d(-p.wheel_a, -p.wheel_b), -beta}};
}

}  // namespace

RoverArm::RoverArm(const RoverSystemParameters& p, const std::string& name)
    : name_(name),
      tree_(Eigen::Vector3d(0.0, 0.0, -p.gravity)),
      drive_(paperWheels(p), p.wheel_radius, p.wheel_spin_inertia) {
  const Inertia<double> rover =
      Inertia<double>::fromCom(p.rover_mass, Eigen::Vector3d(0.0, 0.0, p.rover_com_height),
                               boxInertia(p.rover_mass, p.rover_box));
  const PlanarBase base = addPlanarBase(tree_, rover, name + " rover ");
  Transform<double> frame0;
  frame0.p = Eigen::Vector3d(0.0, 0.0, p.arm_base_height);
  const DhChain chain =
      addDhChain(tree_, base.yaw, frame0, std::vector<DhRow>(p.dh.begin(), p.dh.end()),
                 std::vector<LinkBox>(p.links.begin(), p.links.end()), name + " arm ");
  ee_frame_ = chain.end_frame;
}

template <typename S>
void wheelSpinTerms(const Eigen::Matrix3d& K, const S& psi, const Vec3<S>& qd,
                    Eigen::Matrix<S, 3, 3>& M_w, Vec3<S>& c_w) {
  using std::cos;
  using std::sin;
  const S c = cos(psi);
  const S s = sin(psi);
  Mat3<S> T = Mat3<S>::Zero();  // body twist = T qdot_base
  T(0, 0) = c;
  T(0, 1) = s;
  T(1, 0) = -s;
  T(1, 1) = c;
  T(2, 2) = S(1);
  Mat3<S> D = Mat3<S>::Zero();  // dT/dpsi
  D(0, 0) = -s;
  D(0, 1) = c;
  D(1, 0) = -c;
  D(1, 1) = -s;
  const Mat3<S> Ks = K.cast<S>();
  M_w.noalias() = T.transpose() * Ks * T;
  const Mat3<S> dM = D.transpose() * Ks * T + T.transpose() * Ks * D;  // dM_w/dpsi
  const Vec3<S> dMqd = dM * qd;
  c_w = qd(2) * dMqd;
  c_w(2) -= S(0.5) * qd.dot(dMqd);
}

template <typename S>
void computeRoverArmTerms(const RoverArm& arm, RoverArmTerms<S>& t,
                          const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& q,
                          const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& v) {
  const KinematicTree& tree = arm.tree();
  const int ee = arm.endEffectorFrame();
  computeAllTerms<S>(tree, t.tree, q, v);
  t.G = t.tree.M;
  t.c = t.tree.tau;
  frameJacobian<S>(tree, t.tree, ee, t.J);
  t.Jdot_qdot = frameJdotQdot<S>(tree, t.tree, ee);
  t.ee = framePose<S>(tree, t.tree, ee);
  t.ee_twist = frameVelocity<S>(tree, t.tree, ee);
  Mat3<S> M_w;
  Vec3<S> c_w;
  wheelSpinTerms<S>(arm.drive().spinInertiaMatrix(), q(2), Vec3<S>(v.template head<3>()), M_w, c_w);
  t.G.template topLeftCorner<3, 3>() += M_w;
  t.c.template head<3>() += c_w;
}

template void wheelSpinTerms<double>(const Eigen::Matrix3d&, const double&, const Vec3<double>&,
                                     Eigen::Matrix<double, 3, 3>&, Vec3<double>&);
template void wheelSpinTerms<AutoDiff>(const Eigen::Matrix3d&, const AutoDiff&,
                                       const Vec3<AutoDiff>&, Eigen::Matrix<AutoDiff, 3, 3>&,
                                       Vec3<AutoDiff>&);
template void computeRoverArmTerms<double>(const RoverArm&, RoverArmTerms<double>&,
                                           const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>&,
                                           const Eigen::Ref<const Eigen::Matrix<double, 10, 1>>&);
template void computeRoverArmTerms<AutoDiff>(
    const RoverArm&, RoverArmTerms<AutoDiff>&,
    const Eigen::Ref<const Eigen::Matrix<AutoDiff, 10, 1>>&,
    const Eigen::Ref<const Eigen::Matrix<AutoDiff, 10, 1>>&);

}  // namespace octane::models::multibody
