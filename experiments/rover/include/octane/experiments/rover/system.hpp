#pragma once
/// @file
/// The paper's system (docs/multibody.md, docs/system.md sections 1, 2 and errata): two
/// mecanum-wheel rovers with 7-DOF DH arms whose end-effectors rigidly grasp one common load.
///
/// State y = (q, qdot) in R^40 with q = (x_L, y_L, psi_L, theta_L1..7, x_R, y_R, psi_R,
/// theta_R1..7); input u = (M_L, tau_L, M_R, tau_R) in R^20 with M_i = (F_x, F_y, M_z) the planar
/// rover wrench in the rover frame. Outputs: the contact wrenches Q = (Q_L, Q_R), Q_i = (N_i, F_i)
/// the wrench end-effector i applies to the load, moment about the grasp point, world axes.

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Cholesky>

#include "octane/core/autodiff.hpp"
#include "octane/core/dynamics.hpp"
#include "octane/models/multibody/builders.hpp"
#include "octane/models/multibody/kinematic_tree.hpp"
#include "octane/experiments/rover/paper_constants.hpp"
#include "octane/models/multibody/mecanum.hpp"

namespace octane::experiments {

namespace mb = octane::models::multibody;

/// The rover system's forward-mode autodiff scalars: all 40 states at once (calcDiffByAutodiff),
/// or the 20 states (q_i, qdot_i) of one rover-arm (calcDiff's per-tree pass).
using RoverAutoDiff = AutoDiffScalarN<40>;
using ArmAutoDiff = AutoDiffScalarN<20>;

/// Every number of the system in one place (defaults: docs/system.md). Angles in degrees where the
/// name says _deg. Override from a config file with set(key, value), then call validate().
struct RoverSystemParameters {
  RoverSystemParameters();

  double gravity = 9.81;  ///< m/s^2 along -Z (0 switches gravity off)
  // Rover (body box includes the wheels' mass).
  double rover_mass = 40.0;
  Eigen::Vector3d rover_box{0.5, 0.5, 0.3};
  double rover_com_height = 0.25;
  double arm_base_height = 0.4;  ///< frame 0 of the arm above ground, on the rover's centre
  // Mecanum wheels (eq 7): centres (+-a, +-b), radius s, roller angle beta.
  double wheel_radius = 0.1;
  double wheel_a = 0.2;
  double wheel_b = 0.25;
  double roller_angle_deg = 45.0;
  double wheel_spin_inertia = 0.005;
  // Arm (eq 10) and its link boxes.
  std::array<mb::DhRow, 7> dh;
  std::array<mb::LinkBox, 7> links;
  // Load and grasps (grasp poses in the load frame; by default paperGrasp(): G_R = Rot_z(180 deg)
  // G_L).
  double load_mass = 10.0;
  Eigen::Vector3d load_box{0.4, 1.0, 0.4};
  mb::Transform<double> grasp_L;
  mb::Transform<double> grasp_R;
  // Nominal configuration: load CoM position (axes aligned with the world), rover poses
  // (x, y, psi_deg) and the grasp-IK seed (deg).
  Eigen::Vector3d load_position = paperLoadPosition();
  Eigen::Vector3d rover_L_pose{0.0, -2.2, 90.0};
  Eigen::Vector3d rover_R_pose{0.0, 2.2, -90.0};
  std::array<double, 7> theta0_deg{84.05, 70.89, 52.13, 95.90, 42.10, -80.63, 89.13};
  // Actuator limits (saturation), used by controllers.
  std::array<double, 7> joint_torque_limit{300, 300, 300, 300, 100, 100, 100};
  double wheel_torque_limit = 10.0;
  /// Baumgarte stabilisation of the loop closure: the residual obeys e'' + 2 w e' + w^2 e = 0.
  double stabilisation_frequency = 10.0;  ///< w, rad/s (0 disables)

  /// Throws octane::Error naming the first invalid value (non-positive mass or size, ...).
  void validate() const;
  /// Sets one scalar by key, e.g. "load.mass", "arm.link3.mass", "arm.joint2.alpha_deg",
  /// "rover_L.psi_deg", "limits.joint5_torque". Throws octane::Error for an unknown key (the
  /// message lists the valid ones) or a non-finite value; call validate() after all overrides.
  void set(std::string_view key, double value);
  /// Every key set() accepts.
  std::vector<std::string> keys() const;

 private:
  std::vector<std::pair<std::string, double*>> fields();
};

/// One rover with its arm: a kinematic tree (planar base x, y, psi carrying the rover body, then
/// the DH arm) plus the mecanum wheels' spin inertia.
class RoverArm {
 public:
  static constexpr int kNq = 10;
  RoverArm(const RoverSystemParameters& p, const std::string& name);

  const mb::KinematicTree& tree() const noexcept { return tree_; }
  const mb::MecanumDrive& drive() const noexcept { return drive_; }
  const std::string& name() const noexcept { return name_; }
  int endEffectorFrame() const noexcept { return ee_frame_; }

 private:
  std::string name_;
  mb::KinematicTree tree_;
  mb::MecanumDrive drive_;
  int ee_frame_ = -1;
};

/// Dynamics terms of one rover-arm at a state (eq 17): G qddot + c = B u - J^T Q.
template <typename S>
struct RoverArmTerms {
  explicit RoverArmTerms(const RoverArm& arm) : tree(arm.tree()) {}
  mb::TreeData<S> tree;
  Eigen::Matrix<S, 10, 10> G;  ///< mass matrix including wheel spin inertia
  Eigen::Matrix<S, 10, 1> c;   ///< Coriolis, centrifugal and gravity terms
  Eigen::Matrix<S, 6, 10> J;   ///< end-effector Jacobian (angular; linear), world axes
  mb::Vec6<S> Jdot_qdot;       ///< its time derivative times qdot
  mb::Transform<S> ee;         ///< end-effector pose in the world
  mb::Vec6<S> ee_twist;        ///< end-effector (angular; linear) velocity
  Eigen::Matrix<S, 10, 1> zero = Eigen::Matrix<S, 10, 1>::Zero();
};

/// Computes every term of one rover-arm (G including wheel spin inertia, c, J, Jdot qdot, pose).
template <typename S>
void computeRoverArmTerms(const RoverArm& arm, RoverArmTerms<S>& t,
                          const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& q,
                          const Eigen::Ref<const Eigen::Matrix<S, 10, 1>>& v);

/// Wheel spin inertia in generalised coordinates (x, y, psi): M_w = T^T K T and its Coriolis term
/// c_w = Mdot_w qdot - 1/2 d/dq(qdot^T M_w qdot), T = blkdiag(R(psi)^T, 1), K the body-frame
/// spin inertia.
template <typename S>
void wheelSpinTerms(const Eigen::Matrix3d& K, const S& psi, const mb::Vec3<S>& base_rate,
                    Eigen::Matrix<S, 3, 3>& M_w, mb::Vec3<S>& c_w);

/// Everything the closed-chain system computes at one state, for scalar S.
template <typename S>
struct RoverSystemTerms {
  explicit RoverSystemTerms(const std::array<const RoverArm*, 2>& arms)
      : arm{RoverArmTerms<S>(*arms[0]), RoverArmTerms<S>(*arms[1])} {}
  std::array<RoverArmTerms<S>, 2> arm;  ///< L, R
  // Load (its pose is defined by arm L's grasp; arm R's grasp is the loop closure).
  mb::Transform<S> load_pose;
  mb::Vec6<S> load_twist;                       ///< (Omega; CoM velocity), world axes
  mb::Mat6<S> Mt;                               ///< load mass matrix at the CoM, world axes
  mb::Vec6<S> bt;                               ///< Omega x I Omega and -m g
  std::array<mb::Mat6<S>, 2> GammaT;            ///< grasp point velocity = GammaT_i * load_twist
  std::array<mb::Vec6<S>, 2> GammaT_dot_twist;  ///< d/dt(GammaT_i) * load_twist
  std::array<mb::Vec6<S>, 2> position_error;    ///< grasp pose error (rotation vector; position)
  std::array<mb::Vec6<S>, 2> velocity_error;
  // Constrained forward dynamics.
  std::array<Eigen::LLT<Eigen::Matrix<S, 10, 10>>, 2> G_llt;
  std::array<Eigen::Matrix<S, 10, 6>, 2> Ginv_Jt;
  mb::Mat6<S> Mt_inv;
  Eigen::Matrix<S, 12, 12> schur;
  Eigen::LLT<Eigen::Matrix<S, 12, 12>> schur_llt;
  Eigen::Matrix<S, 20, 1> qdd;
  Eigen::Matrix<S, 12, 1> Q;
  mb::Vec6<S> load_acc;  ///< (dOmega; CoM acceleration)
};

class RoverSystem;

/// Workspace of RoverSystem (what makeWorkspace() returns).
struct RoverSystemData : DynamicsData {
  explicit RoverSystemData(const RoverSystem& system);
  RoverSystemTerms<double> terms;  ///< double evaluation: terms, qdd, Q
  /// The state `terms` were evaluated at (computeTerms, forwardDynamics, calc), and whether
  /// they were at all: users of `terms` check it instead of trusting an earlier call.
  Eigen::Matrix<double, 40, 1> terms_state = Eigen::Matrix<double, 40, 1>::Zero();
  bool terms_valid = false;
  /// True when `terms` hold the evaluation at y.
  bool termsAt(const VectorCRef& y) const {
    return terms_valid && y.size() == 40 && terms_state == y;
  }
  RoverSystemTerms<RoverAutoDiff> ad;  ///< whole-evaluation autodiff (calcDiffByAutodiff only)
  Eigen::Matrix<RoverAutoDiff, 40, 1> y_ad;
  Eigen::Matrix<double, 20, 1> u_buf;
  Eigen::Matrix<double, 12, 20> dQ_du;  ///< Jacobian of the contact wrenches w.r.t. u
  Eigen::Matrix<double, 12, 40> dQ_dy;  ///< and w.r.t. y (filled by calcDiff)

  // calcDiff's workspace. Each tree's terms run in ArmAutoDiff seeded with its own 20 states;
  // the derivative columns below are ordered (q_L, qdot_L, q_R, qdot_R), not as in y.
  RoverSystemTerms<ArmAutoDiff> tree_ad;  ///< per-tree and load terms with 20 directions
  std::array<Eigen::Matrix<ArmAutoDiff, 10, 1>, 2> q_ad, v_ad, qdd_ad;
  std::array<Eigen::Matrix<double, 10, 20>, 2> dres_q;  ///< d(robot equation residual)
  std::array<Eigen::Matrix<double, 10, 20>, 2> Ginv_dres_q;
  Eigen::Matrix<double, 6, 20> dres_load;    ///< d(load Newton-Euler residual), arm L's states
  Eigen::Matrix<double, 12, 40> dres_loop;   ///< d(acceleration-level loop-closure residual)
  Eigen::Matrix<double, 12, 40> dQ_local;    ///< dQ/dy in the column order above
  Eigen::Matrix<double, 20, 40> dqdd_local;  ///< dqdd/dy in the column order above
};

/// The closed-chain system as an octane dynamics model, y' = (qdot, qddot(y, u)).
class RoverSystem final : public ContinuousDynamics {
 public:
  static constexpr int kNq = 20;
  static constexpr int kNx = 40;
  static constexpr int kNu = 20;

  // The layout of y = (q, qdot) and u, by name. arm: 0 = L, 1 = R; c: 0 = x (F_x), 1 = y (F_y),
  // 2 = psi (M_z); j: joint 0..6. Each rover-arm owns ten coordinates (its pose, then its joints)
  // and ten inputs (its planar wrench M_i, then its joint torques tau_i).
  // The blocks of one rover-arm: its ten coordinates in q (and in y), its ten rates in y, its
  // ten inputs in u.
  static constexpr int armCoordinates(int arm) { return RoverArm::kNq * arm; }
  static constexpr int armRates(int arm) { return kNq + armCoordinates(arm); }
  static constexpr int armInputs(int arm) { return RoverArm::kNq * arm; }
  // Single entries of those blocks.
  static constexpr int roverPose(int arm, int c) { return armCoordinates(arm) + c; }
  static constexpr int jointAngle(int arm, int j) { return armCoordinates(arm) + 3 + j; }
  static constexpr int roverVelocity(int arm, int c) { return kNq + roverPose(arm, c); }
  static constexpr int jointRate(int arm, int j) { return kNq + jointAngle(arm, j); }
  static constexpr int roverWrench(int arm, int c) { return armInputs(arm) + c; }
  static constexpr int jointTorque(int arm, int j) { return armInputs(arm) + 3 + j; }

  /// Validates the parameters, builds both rover-arms and solves the nominal grasp IK (throws
  /// octane::Error if it does not converge to 1e-12: unreachable or singular grasp).
  explicit RoverSystem(const RoverSystemParameters& parameters = RoverSystemParameters());

  const RoverSystemParameters& parameters() const noexcept { return params_; }
  const RoverArm& arm(int i) const { return i == 0 ? arm_L_ : arm_R_; }
  const mb::Inertia<double>& loadInertia() const noexcept { return load_inertia_; }
  /// The nominal consistent state (grasp IK from the seed, zero velocity), size 40.
  const Vector& nominalState() const noexcept { return nominal_; }
  std::unique_ptr<RoverSystemData> makeData() const;

  /// All dynamics terms at y (both G_i, c_i, J_i, Jdot_i qdot_i, the load terms, residuals).
  void computeTerms(const VectorCRef& y, RoverSystemData& d) const;
  /// Constrained forward dynamics: d.terms.qdd, d.terms.Q, d.terms.load_acc from one KKT solve.
  /// Throws octane::Error at a singular grasp configuration (constraint Jacobian rank-deficient).
  void forwardDynamics(const VectorCRef& y, const VectorCRef& u, RoverSystemData& d) const;
  /// Robot inverse dynamics: u = B^-1 (G qdd + c + J^T Q) for a motion (y, qdd) and wrenches Q.
  void inverseDynamics(const VectorCRef& y, const VectorCRef& qdd, const VectorCRef& Q,
                       RoverSystemData& d, VectorRef u) const;
  /// Load inverse dynamics: the wrench at the load CoM (moment; force, world axes) that the
  /// grasps must apply, sum_i GammaT_i^T Q_i = Mt load_acc + bt, for the load motion implied by
  /// (y, qdd) through grasp L.
  void loadWrench(const VectorCRef& y, const VectorCRef& qdd, RoverSystemData& d,
                  VectorRef wrench) const;
  /// Loop-closure residuals of grasp R against the load defined by grasp L: position level
  /// (rotation vector; position), velocity level and, given qdd, acceleration level (6 each).
  void constraintResiduals(const VectorCRef& y, const VectorCRef& qdd, RoverSystemData& d,
                           VectorRef position, VectorRef velocity, VectorRef acceleration) const;
  /// Kinetic energy (trees, wheel spin, load) and potential energy (gravity) at y.
  double kineticEnergy(const VectorCRef& y, RoverSystemData& d) const;
  double potentialEnergy(const VectorCRef& y, RoverSystemData& d) const;
  /// Wheel rates (rad/s, 4 per rover: L then R) at y; integrate them to get wheel angles.
  void wheelRates(const VectorCRef& y, VectorRef rates) const;
  /// Minimum-norm wheel torques (4 per rover) for the rover wrenches in u.
  void wheelTorques(const VectorCRef& u, VectorRef torques) const;

  /// Reference implementation of calcDiff: the same outputs (f, fx, fu, dQ_dy, dQ_du) with fx
  /// and dQ_dy from 40-direction autodiff of the whole evaluation, KKT solve included. About 10x
  /// slower than calcDiff; kept to validate it. Throws octane::Error for bad sizes or non-finite
  /// input, like calcDiff.
  void calcDiffByAutodiff(const VectorCRef& x, const VectorCRef& u, RoverSystemData& d) const;

  /// The evaluation behind calc(), generic over the scalar (double or RoverAutoDiff).
  template <typename S>
  void evaluate(const Eigen::Ref<const Eigen::Matrix<S, 40, 1>>& y,
                const Eigen::Ref<const Eigen::Matrix<double, 20, 1>>& u,
                RoverSystemTerms<S>& t) const;
  template <typename S>
  void evaluateTerms(const Eigen::Ref<const Eigen::Matrix<S, 40, 1>>& y,
                     RoverSystemTerms<S>& t) const;

 protected:
  void doCalc(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
              DynamicsData& d) const override;
  void doCalcDiff(const VectorCRef& x, const VectorCRef& u, const VectorCRef& p,
                  DynamicsData& d) const override;
  std::unique_ptr<DynamicsData> doMakeWorkspace() const override;

 private:
  void solveNominal();
  static RoverSystemData& cast(DynamicsData& d);
  /// The load terms (pose, twist, Mt, bt, GammaT, residuals) of t from the end-effector poses
  /// and twists of arm L and arm R (evaluateTerms passes t.arm[i]'s).
  template <typename S>
  void evaluateLoadTerms(const mb::Transform<S>& ee_L, const mb::Vec6<S>& twist_L,
                         const mb::Transform<S>& ee_R, const mb::Vec6<S>& twist_R,
                         RoverSystemTerms<S>& t) const;
  /// fx and dQ_dy at the solution in d.terms (after doCalc): per-tree derivatives pushed through
  /// the KKT factorisation (rover_system_derivatives.cpp).
  void stateDerivatives(const VectorCRef& x, const VectorCRef& u, RoverSystemData& d) const;
  /// fu and dQ_du from the KKT factorisation in d.terms (exact: the dynamics are affine in u).
  void inputDerivatives(const VectorCRef& x, RoverSystemData& d) const;

  RoverSystemParameters params_;
  RoverArm arm_L_;
  RoverArm arm_R_;
  mb::Inertia<double> load_inertia_;  ///< in the load frame (at the CoM)
  Eigen::Matrix3d load_I_com_;
  Vector nominal_;
};

}  // namespace octane::experiments
